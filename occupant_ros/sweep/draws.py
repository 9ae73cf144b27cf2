"""Uniform draws of many seeded generators at once, the numbers numpy gives one generator at a time.

A design draws case i's random factors from ``np.random.default_rng([seed, d])``
(PCG64 seeded through SeedSequence), ``uniform(low, high)`` once per factor in
name order. Building that generator costs about 15 µs, more than the rest of a
case's generation; here the same algorithms (numpy's SeedSequence mixing, PCG64
XSL-RR and its 53-bit doubles) run compiled for all draws of a partition.
``test/test_sweep.py`` compares them with numpy's generators.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_M32 = np.uint64(0xFFFFFFFF)
_INIT_A, _MULT_A = np.uint64(0x43B0D7E5), np.uint64(0x931E8875)
_INIT_B, _MULT_B = np.uint64(0x8B51F9DD), np.uint64(0x58F38DED)
_MIX_L, _MIX_R = np.uint64(0xCA01F9DD), np.uint64(0x4973F715)
_SHIFT16 = np.uint64(16)
# PCG64's 128-bit multiplier, high and low words
_PCG_HI, _PCG_LO = np.uint64(2549297995355413924), np.uint64(4865540595714422341)
_S32, _S64 = np.uint64(32), np.uint64(64)


def entropy_words(x: int) -> list[int]:
    """An int as SeedSequence reads it: 32-bit words, least significant first (0 is one word)."""
    if x == 0:
        return [0]
    out = []
    while x > 0:
        out.append(x & 0xFFFFFFFF)
        x >>= 32
    return out


@njit(cache=True, nogil=True, inline="always")
def _hashmix(value, hc):
    value ^= hc
    hc = (hc * _MULT_A) & _M32
    value = (value * hc) & _M32
    value ^= value >> _SHIFT16
    return value, hc


@njit(cache=True, nogil=True, inline="always")
def _mix(x, y):
    r = ((_MIX_L * x) - (_MIX_R * y)) & _M32
    return r ^ (r >> _SHIFT16)


@njit(cache=True, nogil=True, inline="always")
def _mul64(a, b):
    """Full 128-bit product of two uint64 as (high, low)."""
    a0, a1 = a & _M32, a >> _S32
    b0, b1 = b & _M32, b >> _S32
    p00, p01, p10, p11 = a0 * b0, a0 * b1, a1 * b0, a1 * b1
    mid = (p00 >> _S32) + (p01 & _M32) + (p10 & _M32)
    lo = (p00 & _M32) | ((mid & _M32) << _S32)
    hi = p11 + (p01 >> _S32) + (p10 >> _S32) + (mid >> _S32)
    return hi, lo


@njit(cache=True, nogil=True, inline="always")
def _step(s_hi, s_lo, i_hi, i_lo):
    """state * MULT + inc, mod 2**128."""
    hi, lo = _mul64(s_lo, _PCG_LO)
    hi = hi + s_lo * _PCG_HI + s_hi * _PCG_LO
    lo2 = lo + i_lo
    carry = np.uint64(1) if lo2 < lo else np.uint64(0)
    return hi + i_hi + carry, lo2


@njit(cache=True, nogil=True, inline="always")
def _add(a_hi, a_lo, b_hi, b_lo):
    lo = a_lo + b_lo
    carry = np.uint64(1) if lo < a_lo else np.uint64(0)
    return a_hi + b_hi + carry, lo


@njit(cache=True, nogil=True)
def _uniform_draws(prefix, draws, low, high, out):
    """out[k, f] = default_rng(prefix + words(draws[k])).uniform(low[f], high[f]), factor f in order.

    prefix: the seed's entropy words (uint64 holding uint32); draws (K,) int64."""
    pool = np.zeros(4, dtype=np.uint64)
    words = np.zeros(len(prefix) + 2, dtype=np.uint64)
    state32 = np.zeros(8, dtype=np.uint64)
    for k in range(len(draws)):
        n = len(prefix)
        words[:n] = prefix
        d = np.uint64(draws[k])
        if d == 0:
            words[n] = 0
            n += 1
        else:
            while d > 0:
                words[n] = d & _M32
                d >>= _S32
                n += 1
        # SeedSequence: mix the entropy into a pool of four words
        hc = _INIT_A
        for i in range(4):
            pool[i], hc = _hashmix(words[i] if i < n else np.uint64(0), hc)
        for i_src in range(4):
            for i_dst in range(4):
                if i_src != i_dst:
                    h, hc = _hashmix(pool[i_src], hc)
                    pool[i_dst] = _mix(pool[i_dst], h)
        for i_src in range(4, n):
            for i_dst in range(4):
                h, hc = _hashmix(words[i_src], hc)
                pool[i_dst] = _mix(pool[i_dst], h)
        # generate_state(4, uint64)
        hc = _INIT_B
        for i in range(8):
            v = pool[i % 4] ^ hc
            hc = (hc * _MULT_B) & _M32
            v = (v * hc) & _M32
            state32[i] = v ^ (v >> _SHIFT16)
        seed_hi = state32[0] | (state32[1] << _S32)
        seed_lo = state32[2] | (state32[3] << _S32)
        inc_hi = state32[4] | (state32[5] << _S32)
        inc_lo = state32[6] | (state32[7] << _S32)
        # pcg64 srandom: inc = initseq << 1 | 1; state = 0; step; state += initstate; step
        i_hi = (inc_hi << np.uint64(1)) | (inc_lo >> np.uint64(63))
        i_lo = (inc_lo << np.uint64(1)) | np.uint64(1)
        s_hi, s_lo = _step(np.uint64(0), np.uint64(0), i_hi, i_lo)
        s_hi, s_lo = _add(s_hi, s_lo, seed_hi, seed_lo)
        s_hi, s_lo = _step(s_hi, s_lo, i_hi, i_lo)
        for f in range(len(low)):
            s_hi, s_lo = _step(s_hi, s_lo, i_hi, i_lo)
            x = s_hi ^ s_lo
            rot = s_hi >> np.uint64(58)
            r = (x >> rot) | (x << ((_S64 - rot) & np.uint64(63)))
            u = np.float64(r >> np.uint64(11)) * (1.0 / 9007199254740992.0)
            out[k, f] = low[f] + (high[f] - low[f]) * u


def uniform_draws(seed: int, draws: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """(K, F): for each draw d, default_rng([seed, d]).uniform(low[f], high[f]) for f in order."""
    draws = np.ascontiguousarray(draws, dtype=np.int64)
    out = np.empty((len(draws), len(low)))
    if len(draws):
        _uniform_draws(np.array(entropy_words(seed), dtype=np.uint64), draws,
                       np.ascontiguousarray(low, dtype=float), np.ascontiguousarray(high, dtype=float), out)
    return out
