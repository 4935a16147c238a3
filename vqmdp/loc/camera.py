"""Landmarks and a simulated pinhole camera (thesis Sec. 6.1.2, 6.1.3, App. B.2.4).

App. B's image processing "identifies each landmark at first", then returns d = <h, phi_hat>:
h the landmark's width on the image [px] and phi_hat its direction from the robot [deg, to the
left of the forward axis, the frame of ``tasks.robocup``]. The camera here is a pinhole of
horizontal field of view ``fov_deg`` and ``width_px`` columns (the ERS-210's: 57.6 deg, 176 px,
Sec. 6.1.1), on a head panned by ``pan`` [deg] from the forward axis, whose angle the robot
knows from its joints (Sec. 6.1.3), so phi_hat is given in the body frame. The head visits the
angles ``pan_deg`` in turn, ``frames_per_step`` frames per step of the robot. A landmark of width
w [mm] at distance r is h = f w / r pixels wide, f = (width_px / 2) / tan(fov / 2); it is seen
when its centre lies in the field of view, it is at least ``min_range_mm`` away (App. B drops
r < 300 mm) and at most ``max_range_mm``, and its noisy width rounds to at least one pixel.

Noise: phi_hat = phi* + N(0, phi_sigma_deg^2), h = round(f w / r + N(0, h_sigma_px^2)). The
thesis gives no model of its camera; these two sigmas are the knobs calibrated so that the
uniform MCL standing still shows Sec. 6.1.3's error (results/loc/calibration.csv).

Landmarks (the 2003 field of Sec. 6.1.2: six poles, 103 mm across, "around the field"; the
thesis gives no coordinates) are config: by default the four corners and the two ends of the
halfway line, 100 mm outside the side walls, and the two goals as 600 mm wide landmarks at the
centre of their mouths (their apparent width is taken as constant, a simplification).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from ..tasks.robocup import GOAL, GOAL_WIDTH, OWN_GOAL, wrap_deg

POLE_DIAMETER_MM = 103.0  # Sec. 6.1.2
# the 2003 field's six poles: corners and halfway line ends, 100 mm outside the side walls
DEFAULT_POLES = ((-2100.0, 1450.0), (0.0, 1450.0), (2100.0, 1450.0),
                 (-2100.0, -1450.0), (0.0, -1450.0), (2100.0, -1450.0))
DEFAULT_GOALS = (GOAL, OWN_GOAL)


@dataclass(frozen=True)
class Landmarks:
    """Field positions (K, 2) [mm] and widths (K,) [mm] of the identified landmarks."""

    positions: np.ndarray
    widths: np.ndarray

    @classmethod
    def from_config(cls, poles=DEFAULT_POLES, goals=DEFAULT_GOALS,
                    pole_width: float = POLE_DIAMETER_MM,
                    goal_width: float = GOAL_WIDTH) -> Landmarks:
        pos = np.array(list(poles) + list(goals), dtype=np.float64).reshape(-1, 2)
        widths = np.array([pole_width] * len(poles) + [goal_width] * len(goals))
        return cls(pos, widths)

    def __post_init__(self):
        object.__setattr__(self, "positions",
                           np.ascontiguousarray(self.positions, dtype=np.float64))
        object.__setattr__(self, "widths", np.ascontiguousarray(self.widths, dtype=np.float64))
        if self.positions.ndim != 2 or self.positions.shape[1] != 2:
            raise ValueError("landmark positions must be (K, 2)")
        if self.widths.shape != (self.positions.shape[0],):
            raise ValueError("one width per landmark")

    @property
    def n(self) -> int:
        return self.positions.shape[0]


@dataclass(frozen=True)
class Camera:
    """A pinhole camera on a panning head; noise as the module says."""

    fov_deg: float = 57.6
    width_px: int = 176
    min_range_mm: float = 300.0
    max_range_mm: float = 5000.0
    phi_sigma_deg: float = 18.0  # calibrated (module docstring)
    h_sigma_px: float = 1.0
    pan_deg: tuple = field(default=(-60.0, 0.0, 60.0))  # the head's angles, in turn
    frames_per_step: int = 1  # frames processed per step, at the next pans in turn

    @property
    def focal_px(self) -> float:
        return 0.5 * self.width_px / np.tan(np.radians(0.5 * self.fov_deg))

    def params(self) -> np.ndarray:
        """(focal, half fov, min range, max range, phi sigma, h sigma, frames per step) for
        the kernels."""
        return np.array([self.focal_px, 0.5 * self.fov_deg, self.min_range_mm,
                         self.max_range_mm, self.phi_sigma_deg, self.h_sigma_px,
                         float(self.frames_per_step)])

    def noiseless(self) -> Camera:
        return Camera(self.fov_deg, self.width_px, self.min_range_mm, self.max_range_mm, 0.0,
                      0.0, self.pan_deg, self.frames_per_step)

    @property
    def pans(self) -> np.ndarray:
        return np.asarray(self.pan_deg, dtype=np.float64)


@numba.njit(cache=True)
def landmark_range_bearing(x, y, theta, lx, ly):
    """Distance [mm] and direction [deg, left of forward] of a field point from a pose."""
    return (np.hypot(lx - x, ly - y),
            wrap_deg(np.degrees(np.arctan2(ly - y, lx - x)) - theta))


@numba.njit(cache=True)
def observe_frame(x, y, theta, pan, lm_pos, lm_width, cam, out_id, out_h, out_phi):
    """The landmarks one frame sees from pose (x, y, theta) with the head at ``pan``: writes
    (id, h [px], phi_hat [deg]) rows and returns their count. ``cam``: ``Camera.params()``;
    noise from numba's global generator."""
    focal, half_fov, r_min, r_max, s_phi, s_h = cam[0], cam[1], cam[2], cam[3], cam[4], cam[5]
    n = 0
    for k in range(lm_pos.shape[0]):
        r, phi = landmark_range_bearing(x, y, theta, lm_pos[k, 0], lm_pos[k, 1])
        if r < r_min or r > r_max or abs(wrap_deg(phi - pan)) >= half_fov:
            continue
        h = np.floor(focal * lm_width[k] / r + s_h * np.random.normal() + 0.5)
        if h < 1.0:
            continue
        out_id[n] = k
        out_h[n] = h
        out_phi[n] = wrap_deg(phi + s_phi * np.random.normal())
        n += 1
    return n
