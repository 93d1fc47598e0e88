"""Wall roughness larger than the particle: a stochastic impact angle (Sommerfeld 1992; Sommerfeld & Huber 1999).

Model (docs/physics.md "Wall roughness"). At each impact the particle meets a wall element tilted by a random
roughness angle gamma in the plane of incidence, so that the impact angle seen by the particle is

    (S1) alpha_eff = alpha + gamma,   gamma = Delta_gamma xi,   xi standard normal
         (Sommerfeld 1992, as quoted by Tian, Inthavong, Tu & Yeoh 2007, ANZIAM J. 48, C509, eq. 5)

with alpha the impingement angle from the (smooth) wall plane and Delta_gamma the standard deviation of the
roughness angle (``angle_std_deg``; Sommerfeld & Huber relate it to the roughness height and spacing and the
particle size; here it is an input). gamma > 0 turns the element towards the particle (a steeper impact).

(S2) Shadow effect (Sommerfeld & Huber 1999): a particle arriving at alpha cannot reach an element tilted away
     from it by more than alpha (alpha + gamma <= 0 lies in the shadow of the roughness). Sommerfeld & Huber
     replace the normal distribution of gamma by a modified one, shifted towards positive angles so that no
     particle meets an element at a negative angle (Tian et al. 2007: it "shifts the distribution function
     ... towards the positive side"). We could not read the paper's own expression; we take the form that the
     public secondary descriptions give, the normal distribution conditioned on alpha + gamma > 0 (rejection
     and redraw of shadowed angles): with a = alpha / Delta_gamma,

         f_eff(gamma) = phi(gamma/Delta_gamma) / (Delta_gamma Phi(a))   for gamma > -alpha, 0 otherwise,
         E[gamma]   = Delta_gamma phi(a)/Phi(a),
         Var[gamma] = Delta_gamma^2 [1 - a phi(a)/Phi(a) - (phi(a)/Phi(a))^2]

     (the truncated normal; Johnson, Kotz & Balakrishnan 1994, sec. 10.1). It is drawn by inversion with one
     uniform u per impact, gamma = -Delta_gamma Phi^-1(Phi(a)(1 - u)): no redraw loop.

Implementation. The wall normal n is turned in the plane of incidence, n' = n cos gamma - t sin gamma (t the
incoming tangential direction), so that v.n' = -|v| sin(alpha + gamma); the wall model resolves the impact
against n' and its rebound is used as it is. A rebound that still points into the real wall (possible on an
element tilted towards the particle) has its component along n reversed (our choice: the real wall stops it
elastically; counted in ``RoughWall.into_wall``). Out-of-plane tilt is not modelled (Sommerfeld & Huber's
model is in the plane of incidence).

Random numbers: uniform u of the counter-based stream of :mod:`tracking.dispersion.streams`, keyed on the run's
seed, the particle's global id and a salt naming the patch, with the particle's impact index on that patch as
the counter: the draws do not depend on chunking, threads or other particles. The key differs from the
dispersion stream's (a salted mix), so the two are independent.
"""

from __future__ import annotations

import math
import zlib

import numpy as np

from bouncestick.jit import njit
from tracking.dispersion.streams import inverse_normal_cdf, mix64, stream_key, uniform

from .impact_plane import ImpactPlane

#: the smallest effective angle handed to a wall model, rad (guards rounding at the shadow boundary)
MIN_ANGLE = 1e-9


def salt_of(name: str) -> int:
    """A 63-bit salt naming a patch (and the roughness stream) in the stream key (an int64 for the kernel)."""
    return zlib.crc32(f"roughness:{name}".encode()) * 0x9E3779B97F4A7C15 % 2**63


@njit(cache=True, error_model="numpy")
def sample_roughness_angles(seed, salt, pid, counter, alpha, sigma, out):
    """(S1, S2): out[i] = gamma (rad) of impact i: particle pid[i], its impact index counter[i], impingement
    angle alpha[i] (rad, > 0), roughness angle standard deviation sigma (rad, > 0)."""
    s = np.uint64(salt)
    for i in range(alpha.size):
        key = mix64(stream_key(seed, pid[i]) ^ s)
        u = uniform(key, counter[i], 0)
        a = alpha[i] / sigma
        phi_a = 0.5 * math.erfc(-a / math.sqrt(2.0))  # Phi(a)
        g = -sigma * inverse_normal_cdf(phi_a * (1.0 - u))
        if alpha[i] + g < MIN_ANGLE:  # rounding at the shadow boundary (probability ~1e-16)
            g = MIN_ANGLE - alpha[i]
        out[i] = g


def truncated_moments(alpha, sigma):
    """(S2) closed form: mean and standard deviation of gamma (rad) for impingement angle alpha (rad)."""
    from statistics import NormalDist

    nd = NormalDist()
    a = alpha / sigma
    lam = nd.pdf(a) / nd.cdf(a)
    return sigma * lam, sigma * math.sqrt(1.0 - a * lam - lam**2)


class RoughWall:
    """Draws the roughness angles of a patch's impacts and turns their wall normals (S1, S2)."""

    def __init__(self, angle_std_deg: float, seed: int, name: str):
        self.sigma = math.radians(angle_std_deg)
        self.seed = int(seed)
        self.salt = salt_of(name)
        # impacts so far on this patch, by global particle id, for the particles of the block being tracked:
        # a particle lives in one block, so the block's end forgets them (memory bounded by the block)
        self.counts: dict[int, int] = {}
        self.into_wall = 0  # rebounds reversed because they pointed into the real wall

    def end_block(self) -> None:
        """Forget the impact counters (called when a block's impacts are drained)."""
        self.counts.clear()

    def _counters(self, pid: np.ndarray) -> np.ndarray:
        out = np.empty(pid.size, np.int64)
        for k, p in enumerate(pid.tolist()):  # a particle may hit twice in one batch only in separate calls
            out[k] = self.counts.get(p, 0)
            self.counts[p] = out[k] + 1
        return out

    def angles(self, pid: np.ndarray, alpha_deg: np.ndarray) -> np.ndarray:
        """gamma (rad) for impacts of global particles ``pid`` at impingement angles ``alpha_deg`` (> 0)."""
        pid = np.ascontiguousarray(pid, dtype=np.int64)
        out = np.empty(pid.size)
        sample_roughness_angles(np.int64(self.seed), np.int64(self.salt), pid, self._counters(pid),
                                np.radians(np.asarray(alpha_deg, dtype=float)), self.sigma, out)
        return out

    def tilted_normals(self, velocity, normal, pid):
        """The element normals n' = n cos(gamma) - t sin(gamma) of these impacts (all approaching), and gamma:
        v.n' = -|v| sin(alpha + gamma)."""
        plane = ImpactPlane.from_3d(velocity, normal)
        gamma = self.angles(pid, plane.angle)
        return np.cos(gamma)[:, None] * plane.normal - np.sin(gamma)[:, None] * plane.tangent, gamma

    def plane(self, velocity, normal, spin_3d, pid) -> ImpactPlane:
        """The impact plane of each impact against its rough wall element."""
        tilted, _ = self.tilted_normals(velocity, normal, pid)
        return ImpactPlane.from_3d(velocity, tilted, spin_3d)

    def keep_out_of_wall(self, velocity, normal, stuck):
        """Reverse the real-wall normal component of rebounds that point into the wall (counted)."""
        vn = np.einsum("ij,ij->i", velocity, normal)
        bad = (vn < 0.0) & ~np.asarray(stuck, dtype=bool)
        self.into_wall += int(bad.sum())
        velocity = velocity.copy()
        velocity[bad] -= 2.0 * vn[bad, None] * normal[bad]
        return velocity
