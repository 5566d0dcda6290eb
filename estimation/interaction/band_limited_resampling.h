// Resampling a uniformly sampled signal to another rate without aliasing: low-pass filter, then sample
// (the converters' 25 Hz highD -> 10 Hz). One step does both: each output is the input convolved with a
// continuous windowed-sinc low-pass kernel evaluated at the output instant,
//   y(t) = sum_n x_n h(t - n / f_in) / sum_n h(t - n / f_in),
//   h(tau) = sinc(2 f_c tau) w(tau / T),  w = Blackman window on |tau| <= T,
// normalised per output so a constant passes exactly at any sub-sample offset. With f_c = 3.5 Hz and
// T = 1 s (50 input samples at 25 Hz), measured from 25 to 10 Hz: content up to 2 Hz (vehicle motion)
// passes within 0.02 %, 3.5 Hz at -6 dB, and from the 5 Hz Nyquist of the output up it is attenuated by
// more than 75 dB instead of folding back onto 0-5 Hz.
// Ends are extended by odd reflection (x_{-n} = 2 x_0 - x_n), which keeps a linear trend exact to the end.
#pragma once

#include <vector>

namespace aida::interaction {

struct ResamplingFilter {
  double cutoff_hz = 3.5;    // f_c
  double half_width_s = 1.0;  // T
};

// y at the times first_s + k / out_rate_hz, k = 0..count-1, measured from the instant of x[0]; every time
// must lie within [0, (x.size() - 1) / in_rate_hz]. Throws std::invalid_argument on an empty signal,
// non-positive rates, or an output time outside the signal.
std::vector<double> ResampleBandLimited(const std::vector<double>& x, double in_rate_hz, double first_s, double out_rate_hz, int count,
                                        const ResamplingFilter& filter = {});

}  // namespace aida::interaction
