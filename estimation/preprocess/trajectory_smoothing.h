// Trajectory smoothing of tracked positions before they are differentiated (DESIGN.md sec. 3). Video and
// drone tracking puts noise on positions, and every derivative amplifies it: the raw speeds and
// accelerations of such data are dominated by it. Two smoothers, as the field uses them:
//
//   sEMA (Thiemann, Treiber & Kesting 2008, "Estimating acceleration and lane-changing dynamics from NGSIM
//   trajectory data"): x~_i = sum_k x_k exp(-|i-k| dt / T) / sum_k exp(-|i-k| dt / T) over |i-k| <= D_i,
//   D_i = min(3T/dt, i, n-1-i): a symmetric window that shrinks at the ends, so a linear trend is kept
//   exactly everywhere. T = 0.5 s for positions in the paper.
//   Savitzky-Golay (W, P): the centre value of the least-squares polynomial of degree P over a window of W
//   (odd) samples; exact for polynomials up to degree P; the window shrinks symmetrically at the ends (degree
//   lowered to fit), so the first and last samples are kept.
//
// After smoothing x and y of a track segment, the velocities are the central differences of the smoothed
// positions (one-sided at the ends); the heading is kept as recorded (it gives the direction of travel, which
// a stopped vehicle's differences cannot).
#pragma once

#include <string>
#include <vector>

#include "interaction/track_csv.h"
#include <nlohmann/json.hpp>

namespace aida::preprocess {

struct SmoothingSpec {
  enum class Kind { kNone, kSema, kSavitzkyGolay };
  Kind kind = Kind::kNone;
  double sema_width_s = 0.5;  // T
  int savgol_window = 0, savgol_order = 0;
  std::string Text() const;   // "none", "sema:0.5", "savgol:21,3"
};

// Parses "none", "sema:T" (0 < T <= 10 s) or "savgol:W,P" (W odd, 3 <= W <= 201, 0 <= P < W); InputError
// naming `field` otherwise.
SmoothingSpec ParseSmoothingSpec(const std::string& text, const std::string& field);

// The smoothers of one uniformly sampled series (step dt_s); output has the input's size.
std::vector<double> SmoothSema(const std::vector<double>& x, double width_s, double dt_s);
std::vector<double> SmoothSavitzkyGolay(const std::vector<double>& x, int window, int order);

// Smooths x and y of every segment of `file` by `spec` and replaces vx, vy by the smoothed positions' central
// differences. No-op for kNone.
void SmoothTracks(interaction::TrackFile& file, const SmoothingSpec& spec);

// Kinematics of all tracks (longitudinal acceleration = central difference of |(vx, vy)|, jerk its
// difference): share of |a| > 3 m/s^2 and quantiles of |jerk|, for the before/after summary.
nlohmann::json KinematicsSummary(const std::vector<const interaction::TrackFile*>& files);

}  // namespace aida::preprocess
