"""Noisy sensing of a RoboCup robot's pose and of the ball (Sec. 6.1.3, 6.2.6).

The thesis gives mean errors, not a model; ``SensorNoise`` draws independent Gaussian errors
whose mean magnitudes match: a position error of mean Euclidean length ``position_mm`` (2-D
isotropic, sigma = mean / sqrt(pi / 2)), a heading error of mean |.| ``theta_deg``
(sigma = mean / sqrt(2 / pi)), a relative ball-distance error of mean |.|
``ball_distance_rel`` and a ball-direction error of mean |.| ``ball_phi_deg``, drawn afresh at
every step. Localisation with a filter (App. B) extends this module.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np


@dataclass(frozen=True)
class SensorNoise:
    """Mean error magnitudes of the robot's estimates (Sec. 6.1.3)."""

    position_mm: float = 233.0
    theta_deg: float = 6.5
    ball_distance_rel: float = 0.3
    ball_phi_deg: float = 0.0

    def sigmas(self) -> np.ndarray:
        """(sigma_xy [mm], sigma_theta [deg], sigma_r [relative], sigma_phi [deg])."""
        half_normal = np.sqrt(2.0 / np.pi)  # E|N(0, 1)|
        rayleigh = np.sqrt(np.pi / 2.0)     # E|N(0, I_2)|
        return np.array([self.position_mm / rayleigh, self.theta_deg / half_normal,
                         self.ball_distance_rel / half_normal, self.ball_phi_deg / half_normal])


@numba.njit(cache=True, inline="always")
def sensed_pose_and_ball(x, y, theta, r, phi, sigmas):
    """An estimate of (x, y, theta, r, phi) with the errors of ``SensorNoise.sigmas()``,
    drawn from numba's global generator (seed it with ``np.random.seed`` in the kernel)."""
    return (x + sigmas[0] * np.random.normal(), y + sigmas[0] * np.random.normal(),
            theta + sigmas[1] * np.random.normal(), r * (1.0 + sigmas[2] * np.random.normal()),
            phi + sigmas[3] * np.random.normal())
