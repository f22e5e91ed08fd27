"""Packings from other codes and experiments in, contact networks out.

* :mod:`granet.interop.csv`: particle and contact tables (``id,x,y,radius[,wall]`` and
  ``i,j,normal_force[,tangential_force]``), e.g. from photoelastic experiments;
* :mod:`granet.interop.lammps`: LAMMPS ``dump custom`` (atoms) and ``dump local`` (contacts of
  ``compute property/local`` and ``compute pair/local``) files, and LAMMPS data files written
  from a granet packing;
* :mod:`granet.interop.graphml`: the threshold network as GraphML.

An imported packing keeps its grains' ids (``particle_id``); the GraphML nodes and the LAMMPS
data file's atoms carry them, and GraphML also carries a periodic box.

Every reader refuses a bad file with the file and the line or column named
(:class:`granet.io.GranetFileError`) and returns a validated packing
(:func:`granet.io.packing_from_arrays`). The exact LAMMPS input lines are in docs/interop.md.
"""
