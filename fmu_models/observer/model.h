/* The observer: the streaming bit-state reconstruction of one well (Auriol, Kazemi, Niculescu,
 * MSSP 2021, section 4 online; with torsion section 7.2), one input sample per internal step of
 * the sample interval dt.
 *
 * Per sample (the same operations, in the same order, as Python's
 * estimators.reconstruction.streaming.StreamingReconstructor.update): the optional causal
 * Butterworth low-pass of each channel (second-order sections in transposed direct form II,
 * started at rest at the first sample's value); a ring buffer of the last M = 2 delay + 1
 * filtered samples of each channel, written twice (at slot and slot + M) so that the window
 * is one contiguous run; the FIR matrix's dot product over the window, whose outputs are
 * (v, w~[, Omega, tau]) at the bit delay samples back; the bit force w(L) = w~(L) + W_g(L)
 * (the buoyed weight at the bit, eq. 7's gravity offset). The well enters only through the
 * resource file resources/observer.bin (resource.c): the C code has no well-specific logic.
 *
 * Sampling. At grid time t_k = start + k dt the committed state holds the samples 0 .. k - 1;
 * the outputs at t_k take the inputs set at t_k as sample k (direct feedthrough: the filter
 * and window are advanced on a copy), and the step from t_k to t_k+1 commits that sample
 * (the inputs are held over the step: the layer gives model_step the values at t_k+1, which
 * without input derivatives are those set at t_k).
 *
 * This header names the model's state arrays and includes the interface every model
 * implements (model_interface.h, the FMI layer's).
 */
#ifndef MODEL_H
#define MODEL_H

/* The state arrays, in the order FMU states copy them: the scalars (the next slot of the
 * ring buffer, the samples it holds, whether the low-pass has started); the low-pass state
 * (channels x sections x 2; empty without low-pass); the ring buffer (channels x 2 M). */
enum { MODEL_STATE_SCALARS, MODEL_STATE_LOWPASS, MODEL_STATE_BUFFER, MODEL_STATE_ARRAYS };

#include "model_interface.h"

#endif
