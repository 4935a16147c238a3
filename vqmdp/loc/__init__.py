"""Monte Carlo localisation of a RoboCup robot (thesis Sec. 6.1.3, App. B).

- ``camera``: the landmarks of the field (config) and a simulated pinhole camera giving
  App. B's observations d = <h, phi_hat> (a landmark's width in pixels and its direction);
- ``model``: the sensor model of Eq. B.9 tabulated as the thesis did (a random walk of the
  robot, bins of 1 deg, 100 mm, 3 px), with p(l | d) for sensor resetting;
- ``mcl``: one particle filter with the variants of the thesis: the uniform MCL of Sec. 6.1.3
  (inconsistent particles erased, restored between the survivors, expansion resetting when none
  is left) and App. B's MCL with sensor resetting (Eq. B.5-B.7), expansion resetting (Eq. B.8)
  and their blend.

It sits on the RoboCup ground (``tasks.robocup``: field, walls, rigid motion); the simulators
(``sim``) use it.
"""
