"""Protocol settings the DEM tests pin, whatever the defaults are."""

#: the pressure servo at P* = 100 m g/d (the protocol of granet 0.1 but with the walls moving
#: together): the tests of the servo, of the wall pressure at the target and of the overlap
#: ∝ P*/k_n run on it
SERVO = {
    "stopping": "servo",
    "target_pressure": 100.0,
    "wall_speed": 2.0,
    "kinetic_energy_tolerance": 1.0e-5,
}
