"""The Observer FMU's resource file ``resources/observer.bin``: the well's reconstruction as numbers.

Everything well-specific the observer needs, computed in Python by
:class:`estimators.reconstruction.streaming.StreamingReconstructor` and read by the C model
(``fmu_models/observer/resource.c``), which checks it before use. All integers are unsigned 32-bit
and all reals IEEE-754 doubles, little-endian, in this order:

====================  =====================================================================
field                 meaning
====================  =====================================================================
magic (8 bytes)       ``DCOBSV1`` and a zero byte: the format and its version
channels              2 (v, w~) or 4 (v, w~, Omega, tau): 4 means torsion
window                M = 2 delay + 1, the samples the FIR window holds
delay                 the FIR's advance (samples): the estimates are of this many samples back
sections              second-order sections of the causal low-pass (0: no low-pass)
sample_interval       dt (s)
gravity               the buoyed weight of the string at the bit, W_g(L) (N): added to w~(L)
cutoff                the low-pass cut-off (Hz; 0 without)
latency               delay dt plus the low-pass group delay (s)
sos                   sections x 6: b0 b1 b2 a0 a1 a2 of each section (scipy's ``sos``)
zi                    sections x 2: the sections' state at rest for a unit input (``sosfilt_zi``)
weights               channels x channels x M: weights[i][j][m] multiplies channel j's m-th
                      oldest sample of the window in output i (of (v, w~, Omega, tau) at the bit)
checksum              CRC-32 (IEEE 802.3, zlib's) of every byte before it
====================  =====================================================================
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

from fmu_models.observer.variables import RESOURCE_MAGIC

MAGIC = RESOURCE_MAGIC.encode() + b"\0"


def encode(
    *,
    sample_interval: float,
    delay: int,
    gravity: float,
    cutoff: float | None,
    latency: float,
    sos: np.ndarray | None,
    zi: np.ndarray | None,
    weights: np.ndarray,
) -> bytes:
    """The bytes of ``observer.bin`` (see the module docstring; ``weights``: channels x channels*M, as
    :attr:`~estimators.reconstruction.streaming.StreamingReconstructor.weights_`)."""
    channels = weights.shape[0]
    window = 2 * delay + 1
    if channels not in (2, 4) or weights.shape != (channels, channels * window):
        raise ValueError(f"weights: shape {weights.shape} (allowed: (2, 2 M) or (4, 4 M), M = 2 delay + 1 = {window})")
    sections = 0 if sos is None else sos.shape[0]
    head = MAGIC + struct.pack(
        "<4I4d", channels, window, delay, sections, sample_interval, gravity, cutoff or 0.0, latency
    )
    filters = (
        b"" if sos is None else np.ascontiguousarray(sos, "<f8").tobytes() + np.ascontiguousarray(zi, "<f8").tobytes()
    )
    body = head + filters + np.ascontiguousarray(weights, "<f8").tobytes()
    return body + struct.pack("<I", zlib.crc32(body))
