// SPDX-License-Identifier: MIT
#pragma once
/// @file eta_clock.hpp
/// The ETA of a long run's progress lines: the remaining simulated time at the rate this process
/// has achieved, measured from the first report it made. After a resume the simulated time before
/// the checkpoint was not computed in this process's elapsed time, so a rate over the whole
/// simulated time (time / elapsed) would overstate it and the ETA would come out far too short.

namespace ctrfe::app {

class EtaClock {
 public:
  /// Seconds to go at `time` of `end_time` [s simulated] after `elapsed_s` of this process's wall
  /// time; 0 until the run has advanced past its first report.
  double operator()(double time, double end_time, double elapsed_s) {
    if (!started_) {
      started_ = true;
      t0_ = time;
      e0_ = elapsed_s;
    }
    const double done = time - t0_;
    return done > 0.0 ? (elapsed_s - e0_) * (end_time - time) / done : 0.0;
  }

 private:
  bool started_ = false;
  double t0_ = 0.0, e0_ = 0.0;
};

}  // namespace ctrfe::app
