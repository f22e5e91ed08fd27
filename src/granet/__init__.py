"""granet: contact networks of 2D granular packings.

Subpackages
-----------
granet.dem      soft-particle discrete-element simulation producing jammed packings
granet.network  contact-network metrics as a function of the force threshold f/<F>
granet.io       packing and metrics files (netCDF), written atomically, read with validation
"""

__version__ = "0.1.0"
