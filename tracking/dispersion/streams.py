"""Counter-based random numbers: every draw is a pure function of (run seed, particle id, counter, slot).

A particle's random numbers therefore do not depend on the thread that computes it, on how the cloud is
split into batches or tracker calls, or on the other particles: the stream of particle `pid` is the same
wherever it is computed.  The hash is the output function of splitmix64 (Steele, Lea & Flood 2014, "Fast
splittable pseudorandom number generators", OOPSLA; the `mix64` variant with constants of Stafford's
"Mix13"): a bijective 64-bit mixer, so distinct counters give distinct, well-scrambled words.
Normals are the inverse normal CDF of one uniform each, by Wichura's (1988) rational approximation
(Algorithm AS 241, PPND16, Applied Statistics 37, 477-484; relative accuracy about 1e-16): no trigonometric
functions, and a logarithm only in the tails (15 % of the draws), which makes it several times cheaper than
the Box & Muller (1958) transform.
"""

from __future__ import annotations

import math

import numpy as np

from bouncestick.jit import njit

GOLDEN_GAMMA = np.uint64(0x9E3779B97F4A7C15)  # splitmix64's increment (odd, 2^64 / golden ratio)
SLOTS = 8  # random words per counter value (an eddy or a step uses at most this many)


@njit(cache=True, error_model="numpy", inline="always")
def mix64(z):
    """splitmix64's finaliser (Steele et al. 2014, Stafford's Mix13): a bijection of 64-bit words."""
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@njit(cache=True, error_model="numpy", inline="always")
def stream_key(seed, pid):
    """The key of particle pid's stream in the run with this seed (both integers >= 0)."""
    return mix64(mix64(np.uint64(seed) * GOLDEN_GAMMA + GOLDEN_GAMMA) ^ (np.uint64(pid) * GOLDEN_GAMMA))


@njit(cache=True, error_model="numpy", inline="always")
def uniform(key, counter, slot):
    """Uniform in (0, 1) (never 0 or 1): the (counter * SLOTS + slot)-th splitmix64 output of the stream,
    its upper 53 bits centred in their interval."""
    n = np.uint64(counter) * np.uint64(SLOTS) + np.uint64(slot) + np.uint64(1)
    h = mix64(key + n * GOLDEN_GAMMA)
    return (float(h >> np.uint64(11)) + 0.5) * (1.0 / 9007199254740992.0)


@njit(cache=True, error_model="numpy", inline="always")
def inverse_normal_cdf(p):
    """The standard normal quantile of p in (0, 1): Wichura (1988), AS 241 (PPND16), its three rational
    approximations (|p - 1/2| <= 0.425; r = sqrt(-ln min(p, 1-p)) <= 5; r > 5), coefficients as published
    (also in CPython's statistics module)."""
    q = p - 0.5
    if abs(q) <= 0.425:
        r = 0.180625 - q * q
        num = (((((((2.5090809287301226727e+3 * r + 3.3430575583588128105e+4) * r + 6.7265770927008700853e+4) * r
                    + 4.5921953931549871457e+4) * r + 1.3731693765509461125e+4) * r + 1.9715909503065514427e+3) * r
                + 1.3314166789178437745e+2) * r + 3.3871328727963666080e+0) * q
        den = (((((((5.2264952788528545610e+3 * r + 2.8729085735721942674e+4) * r + 3.9307895800092710610e+4) * r
                    + 2.1213794301586595867e+4) * r + 5.3941960214247511077e+3) * r + 6.8718700749205790830e+2) * r
                + 4.2313330701600911252e+1) * r + 1.0)
        return num / den
    r = math.sqrt(-math.log(p if q <= 0.0 else 1.0 - p))
    if r <= 5.0:
        r -= 1.6
        num = (((((((7.74545014278341407640e-4 * r + 2.27238449892691845833e-2) * r + 2.41780725177450611770e-1) * r
                    + 1.27045825245236838258e+0) * r + 3.64784832476320460504e+0) * r + 5.76949722146069140550e+0) * r
                + 4.63033784615654529590e+0) * r + 1.42343711074968357734e+0)
        den = (((((((1.05075007164441684324e-9 * r + 5.47593808499534494600e-4) * r + 1.51986665636164571966e-2) * r
                    + 1.48103976427480074590e-1) * r + 6.89767334985100004550e-1) * r + 1.67638483018380384940e+0) * r
                + 2.05319162663775882187e+0) * r + 1.0)
    else:
        r -= 5.0
        num = (((((((2.01033439929228813265e-7 * r + 2.71155556874348757815e-5) * r + 1.24266094738807843860e-3) * r
                    + 2.65321895265761230930e-2) * r + 2.96560571828504891230e-1) * r + 1.78482653991729133580e+0) * r
                + 5.46378491116411436990e+0) * r + 6.65790464350110377720e+0)
        den = (((((((2.04426310338993978564e-15 * r + 1.42151175831644588870e-7) * r + 1.84631831751005468180e-5) * r
                    + 7.86869131145613259100e-4) * r + 1.48753612908506148525e-2) * r + 1.36929880922735805310e-1) * r
                + 5.99832206555887937690e-1) * r + 1.0)
    x = num / den
    return -x if q < 0.0 else x


@njit(cache=True, error_model="numpy", inline="always")
def normal(key, counter, slot):
    """A standard normal: the inverse normal CDF of the uniform of this slot."""
    return inverse_normal_cdf(uniform(key, counter, slot))


@njit(cache=True, error_model="numpy")
def normals3(seed, pid, counter, out):
    """Three standard normals of (seed, pid, counter) into out[0:3] (slots 0-2; for tests and tools)."""
    key = stream_key(seed, pid)
    for j in range(3):
        out[j] = normal(key, counter, j)
