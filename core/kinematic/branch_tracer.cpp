// SPDX-License-Identifier: MIT
#include "core/kinematic/branch_tracer.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ctrfe::kinematic {

namespace {

using BigMat =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTubes + 1, kMaxTubes + 1>;
using BigVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTubes + 1, 1>;

constexpr double kNaturalMinSlope = 0.5;  ///< |t_p| above which fixed-p steps are safe
constexpr double kJumpTolerance = 0.2;    ///< [rad] a fixed-p solve farther than this jumped branch
constexpr double kMinStep = 1e-10;        ///< [rad] smallest arclength step before giving up
constexpr int kCorrectorIterations = 12;

/// A point of the branch with its shot (Jacobian) and unit tangent.
struct Point {
  Vec x;
  double p = 0.0;
  Shot shot;
  Vec tx;
  double tp = 0.0;
  double det = 0.0;
};

std::string describe(double p) {
  std::ostringstream s;
  s.precision(6);
  s << "motor input " << p * 180.0 / M_PI << " deg";
  return s.str();
}

class Sweep {
 public:
  Sweep(const TwistBvp& bvp, double from, double to, double step, SweepTrace& out,
        const std::function<bool()>& cancelled)
      : bvp_(bvp),
        cancelled_(cancelled),
        n_(bvp.tubes().size()),
        act_(bvp.tubes().actuated()),
        dir_(to >= from ? 1.0 : -1.0),
        out_(out) {
    const double span = std::abs(to - from);
    const auto k_max = static_cast<long>(std::floor(span / step + 1e-9));
    for (long k = 0; k <= k_max; ++k) grid_.push_back(from + dir_ * static_cast<double>(k) * step);
    if (std::abs(grid_.back() - to) > 1e-12) grid_.push_back(to);
    h_max_ = step;
  }

  void run(const Vec& guess) {
    Point a;
    a.x = guess;
    a.p = grid_.front();
    solve_fixed(a, "the start of the sweep");
    Vec tx0 = Vec::Zero(n_);
    set_tangent(a, tx0, dir_);
    stable_det_sign_ = a.det > 0 ? 1 : -1;
    record(a);
    std::size_t k = 1;
    double h = h_max_;
    while (k < grid_.size()) {
      if (cancelled_ && cancelled_()) throw SweepCancelled("sweep cancelled at " + describe(a.p));
      Point b;
      if (std::abs(a.tp) >= kNaturalMinSlope && natural_step(a, grid_[k], b)) {
        record(b);
        a = std::move(b);
        ++k;
        continue;
      }
      h = arclength_step(a, h, b);
      if (b.tp * dir_ <= 0.0) {
        Point fold = locate_fold(a, b);
        record_crossed(a, fold, k);
        a = snap(fold, b);
      } else {
        record_crossed(a, b, k);
        a = std::move(b);
      }
    }
  }

 private:
  /// Bordered tangent: [J F_p; t_prev^T] t = [0; 1], normalised; keeps t_prev's orientation.
  void set_tangent(Point& z, const Vec& tx_prev, double tp_prev) const {
    BigMat B = BigMat::Zero(n_ + 1, n_ + 1);
    B.topLeftCorner(n_, n_) = z.shot.jacobian;
    B(act_, n_) = -1.0;  // F_p: only the actuated tube's input moves with p
    B.row(n_).head(n_) = tx_prev.transpose();
    B(n_, n_) = tp_prev;
    BigVec e = BigVec::Zero(n_ + 1);
    e(n_) = 1.0;
    BigVec t = B.partialPivLu().solve(e);
    t.normalize();
    z.tx = t.head(n_);
    z.tp = t(n_);
    z.det = z.shot.jacobian.determinant();
  }

  void solve_fixed(Point& z, const char* where) {
    const NewtonReport rep = bvp_.solve(z.p, z.x, z.shot);
    out_.newton_iterations += rep.iterations;
    if (!rep.converged)
      throw std::runtime_error("kinematic model: Newton did not converge at " + describe(z.p) +
                               " (" + where + "; residual " + std::to_string(rep.residual) +
                               " rad after " + std::to_string(rep.iterations) + " iterations)");
  }

  bool natural_step(const Point& a, double p_next, Point& b) {
    b.p = p_next;
    const Vec predicted = a.x + a.tx * ((p_next - a.p) / a.tp);
    b.x = predicted;
    const NewtonReport rep = bvp_.solve(p_next, b.x, b.shot);
    out_.newton_iterations += rep.iterations;
    if (!rep.converged || (b.x - predicted).cwiseAbs().maxCoeff() > kJumpTolerance) return false;
    set_tangent(b, a.tx, a.tp);
    return (b.det > 0) == (a.det > 0) && b.tp * dir_ > 0.0;
  }

  /// Corrector for F = 0 and t_a^T (z - z_a) = h from the predictor z_a + h t_a.
  bool correct(const Point& a, double h, Point& b) {
    b.x = a.x + h * a.tx;
    b.p = a.p + h * a.tp;
    for (int it = 0; it < kCorrectorIterations; ++it) {
      bvp_.shoot(b.x, b.shot, true);
      const Vec f = bvp_.residual(b.shot, b.p);
      ++out_.newton_iterations;
      if (f.cwiseAbs().maxCoeff() <= bvp_.tolerance()) return true;
      BigMat B = BigMat::Zero(n_ + 1, n_ + 1);
      B.topLeftCorner(n_, n_) = b.shot.jacobian;
      B(act_, n_) = -1.0;
      B.row(n_).head(n_) = a.tx.transpose();
      B(n_, n_) = a.tp;
      BigVec r(n_ + 1);
      r.head(n_) = -f;
      r(n_) = -(a.tx.dot(b.x - a.x) + a.tp * (b.p - a.p) - h);
      BigVec d = B.partialPivLu().solve(r);
      const double big = d.cwiseAbs().maxCoeff();
      if (!std::isfinite(big)) return false;
      if (big > 0.5) d *= 0.5 / big;
      b.x += d.head(n_);
      b.p += d(n_);
    }
    return false;
  }

  /// One arclength step from a (halving h on failure); returns the step size to try next.
  double arclength_step(const Point& a, double h, Point& b) {
    while (!correct(a, h, b)) {
      h *= 0.5;
      if (h < kMinStep)
        throw std::runtime_error("kinematic model: continuation stalled at " + describe(a.p) +
                                 ": the corrector fails even for an arclength step of " +
                                 std::to_string(kMinStep) + " rad");
    }
    ++out_.continuation_steps;
    set_tangent(b, a.tx, a.tp);
    return std::min(h_max_, 1.5 * h);
  }

  /// Fixed-p states at the grid inputs crossed between a and b (moving forward).
  void record_crossed(const Point& a, const Point& b, std::size_t& k) {
    while (k < grid_.size() && (grid_[k] - a.p) * dir_ > 0.0 && (grid_[k] - b.p) * dir_ <= 0.0) {
      Point g;
      g.p = grid_[k];
      const double w = (g.p - a.p) / (b.p - a.p);
      g.x = a.x + w * (b.x - a.x);
      solve_fixed(g, "a sampled state");
      record(g);
      ++k;
    }
  }

  /// The fold between a (t_p dir > 0) and b (t_p dir < 0): Illinois iteration on t_p along the
  /// arclength from a.
  Point locate_fold(const Point& a, const Point& b) {
    double sl = 0.0, gl = a.tp * dir_;
    double sr = a.tx.dot(b.x - a.x) + a.tp * (b.p - a.p), gr = b.tp * dir_;
    Point z = b;
    int side = 0;
    for (int it = 0; it < 100 && sr - sl > 1e-14; ++it) {
      const double s = (sl * gr - sr * gl) / (gr - gl);
      if (!correct(a, s, z))
        throw std::runtime_error("kinematic model: fold location failed near " + describe(b.p));
      set_tangent(z, a.tx, a.tp);
      const double gz = z.tp * dir_;
      if (std::abs(gz) < 1e-15) break;
      if ((gz > 0.0) == (gl > 0.0)) {
        sl = s;
        gl = gz;
        if (side == -1) gr *= 0.5;
        side = -1;
      } else {
        sr = s;
        gr = gz;
        if (side == 1) gl *= 0.5;
        side = 1;
      }
    }
    return z;
  }

  /// From the fold, follows the branch on until it crosses the fold input forward on a stable
  /// part; records the two states and the snap, and returns the landing state.
  Point snap(const Point& fold, const Point& past) {
    Point c = past;
    double h = h_max_, travelled = 0.0;
    const double max_travel = 8.0 * M_PI * static_cast<double>(n_);
    while (travelled < max_travel) {
      Point d;
      const double used = h;
      h = arclength_step(c, h, d);
      travelled += used;
      if ((c.p - fold.p) * dir_ < 0.0 && (d.p - fold.p) * dir_ >= 0.0) {
        Point land;
        land.p = fold.p;
        const double w = (fold.p - c.p) / (d.p - c.p);
        land.x = c.x + w * (d.x - c.x);
        solve_fixed(land, "the state after a snap");
        set_tangent(land, d.tx, d.tp);
        if ((land.det > 0 ? 1 : -1) == stable_det_sign_ && land.tp * dir_ > 0.0) {
          record(fold);
          record(land);
          out_.snaps.push_back({fold.p, fold.shot.alpha_measure, land.shot.alpha_measure});
          return land;
        }
      }
      c = std::move(d);
    }
    throw std::runtime_error("kinematic model: after the fold at " + describe(fold.p) +
                             " the branch did not return to that input within " +
                             std::to_string(max_travel) + " rad of arclength; no state to snap to");
  }

  void record(const Point& z) { out_.states.push_back({z.p, z.x, z.shot.alpha_measure}); }

  const TwistBvp& bvp_;
  const std::function<bool()>& cancelled_;
  int n_, act_;
  double dir_;
  SweepTrace& out_;
  std::vector<double> grid_;
  double h_max_ = 0.0;
  int stable_det_sign_ = 1;
};

}  // namespace

SweepTrace BranchTracer::sweep(double from, double to, double step, const Vec& start_guess) const {
  if (!(step > 0.0)) throw std::invalid_argument("sweep step must be > 0");
  SweepTrace trace;
  Sweep(*bvp_, from, to, step, trace, cancelled_).run(start_guess);
  return trace;
}

}  // namespace ctrfe::kinematic
