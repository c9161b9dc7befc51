// SPDX-License-Identifier: MIT
// The linearised closed loop (stability.hpp): plant, delay, controller, and their eigenvalues.
#include "stability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unsupported/Eigen/MatrixFunctions>

#include "exo/app/control_loop.hpp"
#include "exo/control/oustaloup_parallel.hpp"
#include "exo/model/exo_model.hpp"
#include "exo/model/force_weighting.hpp"
#include "exo/plant/plant.hpp"

namespace exo::study {
namespace {

using Eigen::MatrixXd;
using Vec5 = Eigen::Matrix<double, 5, 1>;
using control::ControllerKind;
constexpr double kPi = 3.14159265358979323846;
constexpr int kJoints = 5;
constexpr int kMeasurements = 13;  // q (5), q' (5), f_c (3, base frame)

// A signal of the controller as a linear map of its state x(k) and the measurement y(k).
struct Lin {
  MatrixXd x, y;
  Lin operator+(const Lin& o) const { return {x + o.x, y + o.y}; }
  Lin operator-(const Lin& o) const { return {x - o.x, y - o.y}; }
};
Lin operator*(const MatrixXd& m, const Lin& s) {
  return {m * s.x, m * s.y};
}
Lin operator*(double k, const Lin& s) {
  return {k * s.x, k * s.y};
}

// The controller under construction: states are allocated first, then their updates set.
class Builder {
 public:
  int Allocate(int n) {
    const int first = states_;
    states_ += n;
    return first;
  }
  void Finish() {
    next_.x = MatrixXd::Zero(states_, states_);
    next_.y = MatrixXd::Zero(states_, kMeasurements);
  }
  Lin Zero(int rows) const {
    return {MatrixXd::Zero(rows, states_), MatrixXd::Zero(rows, kMeasurements)};
  }
  Lin State(int first, int n) const {
    Lin s = Zero(n);
    s.x.block(0, first, n, n).setIdentity();
    return s;
  }
  Lin Measurement(int first, int n) const {
    Lin s = Zero(n);
    s.y.block(0, first, n, n).setIdentity();
    return s;
  }
  void SetNext(int first, const Lin& value) {
    next_.x.middleRows(first, value.x.rows()) = value.x;
    next_.y.middleRows(first, value.y.rows()) = value.y;
  }
  LinearController Controller(const Lin& u) const { return {next_.x, next_.y, u.x, u.y}; }

 private:
  int states_ = 0;
  Lin next_;
};

// The nominal model's terms about q0 at rest: G'(q0) by central differences and M(q0).
struct ModelLinearisation {
  Eigen::Matrix<double, 5, 5> gravity_gradient, mass;
  Eigen::Matrix<double, 3, 5> jacobian;
  Eigen::Matrix<double, 5, 5> link_gravity;  // Slotine-Li's Y at rest: each link's share of G
};

ModelLinearisation LineariseModel(const Vec5& q0) {
  const auto chain = model::MakeExoChain<double>();
  ModelLinearisation m;
  const Vec5 zero = Vec5::Zero();
  const auto gravity = [&](const Vec5& q) {
    return model::InverseDynamics(chain, model::ComputeKinematics(chain, q), zero, zero);
  };
  const double h = 1e-6;
  for (int i = 0; i < kJoints; ++i) {
    Vec5 up = q0, down = q0;
    up[i] += h;
    down[i] -= h;
    m.gravity_gradient.col(i) = (gravity(up) - gravity(down)) / (2 * h);
  }
  const auto kin = model::ComputeKinematics(chain, q0);
  const Vec5 g0 = gravity(q0);
  for (int i = 0; i < kJoints; ++i) {
    m.mass.col(i) = model::InverseDynamics(chain, kin, zero, Vec5(Vec5::Unit(i))) - g0;
  }
  m.jacobian = model::ToolJacobian(kin);
  m.link_gravity = model::LinkContributions(chain, kin, zero, zero, zero);
  return m;
}

// The parallel sections of one fractional operator: v+ = (1 - delta) v + delta x,
// out = d0 x + g . v+ (oustaloup_parallel.hpp).
struct Sections {
  std::vector<double> delta, gain;
  double direct = 0;
};

bool DesignSections(const control::OustaloupSpec& spec, Sections* out) {
  control::ParallelOustaloup<64> design;
  if (control::DecomposeOustaloup<64>(spec, &design) != control::OustaloupCheck::kOk) return false;
  out->delta.assign(design.delta.begin(), design.delta.begin() + design.sections);
  out->gain.assign(design.gain.begin(), design.gain.begin() + design.sections);
  out->direct = design.direct_gain;
  return true;
}

// Allocates the operator's states for every joint; returns its output for `input` (5 rows).
Lin Operator(Builder* b, int first, const Sections& sections, const Lin& input) {
  const int m = static_cast<int>(sections.delta.size());
  Lin out = b->Zero(kJoints);
  for (int i = 0; i < kJoints; ++i) {
    const int base = first + i * m;
    const Lin x = MatrixXd(MatrixXd::Identity(kJoints, kJoints).row(i)) * input;
    Lin next = b->Zero(m);
    Lin y = sections.direct * x;
    for (int k = 0; k < m; ++k) {
      const double d = sections.delta[static_cast<std::size_t>(k)];
      const double g = sections.gain[static_cast<std::size_t>(k)];
      const Lin v = b->State(base + k, 1);
      const Lin v_next = (1 - d) * v + d * x;
      next.x.row(k) = v_next.x;
      next.y.row(k) = v_next.y;
      y = y + g * v_next;
    }
    b->SetNext(base, next);
    out.x.row(i) = y.x;
    out.y.row(i) = y.y;
  }
  return out;
}

MatrixXd Diagonal(const Vec5& v) {
  return MatrixXd(v.asDiagonal());
}

// The cuff force the law sees (measurement_filters.hpp): the sensor's sample, optionally its mean
// with the last sample (3 states from `mean`), then with a corner `cutoff_hz` > 0 its low-pass
// f+ = (1 - alpha) f + alpha x (3 states from `low_pass`).
struct ForceFilter {
  int mean = -1;
  int low_pass = -1;
  double cutoff_hz = 0;
};
ForceFilter AllocateForceFilter(Builder* b, double cutoff_hz, bool two_sample_mean) {
  ForceFilter filter;
  filter.mean = two_sample_mean ? b->Allocate(3) : -1;
  filter.low_pass = cutoff_hz > 0 ? b->Allocate(3) : -1;
  filter.cutoff_hz = cutoff_hz;
  return filter;
}
Lin CuffForce(Builder* b, const ForceFilter& filter, double period_s) {
  const Lin sample = b->Measurement(2 * kJoints, 3);
  Lin x = sample;
  if (filter.mean >= 0) {
    x = 0.5 * (sample + b->State(filter.mean, 3));
    b->SetNext(filter.mean, sample);
  }
  if (filter.low_pass < 0) return x;
  const double alpha = 1 - std::exp(-2 * kPi * filter.cutoff_hz * period_s);
  const Lin filtered = (1 - alpha) * b->State(filter.low_pass, 3) + alpha * x;
  b->SetNext(filter.low_pass, filtered);
  return filtered;
}

LinearController SlidingMode(ControllerKind kind, const control::ControllerParams<double, 5>& p,
                             const ModelLinearisation& model, double period_s,
                             std::string* linearised, std::string* note) {
  const control::SlidingModeParams<double>& sm = p.sliding;
  const control::FeedforwardParams<double, 5>& ff = p.feedforward;
  const bool wearable = kind == ControllerKind::kAfitsmc;
  const bool smc = kind == ControllerKind::kSmc;
  const auto spec = [&](double order) {
    return control::OustaloupSpec{order,
                                  sm.sections,
                                  wearable ? sm.memory_band_low_rad_s : sm.band_low_rad_s,
                                  sm.band_high_rad_s,
                                  sm.sample_time_s,
                                  control::Discretization::kTustin};
  };
  Sections first, second;
  if (!smc &&
      (!DesignSections(spec(sm.order1), &first) || !DesignSections(spec(sm.order2), &second))) {
    *linearised = "none";
    *note = "the fractional operators' band is refused (the controller would not configure)";
    return {};
  }
  // |x|^gamma sgn x has slope 0 at 0 for gamma > 1, 1 for gamma = 1, none below.
  if (!smc && sm.gamma < 1) {
    *linearised = "none";
    *note = "gamma < 1: |e|^gamma sgn e has no slope at e = 0";
    return {};
  }
  const bool second_linear = !smc && sm.gamma == 1;
  Builder b;
  const int prev = b.Allocate(kJoints), est = b.Allocate(kJoints);
  const int m1 = static_cast<int>(first.delta.size()), m2 = static_cast<int>(second.delta.size());
  const int op1 = smc ? 0 : b.Allocate(kJoints * m1);
  const int op2 = second_linear ? b.Allocate(kJoints * m2) : 0;
  const int integral = smc ? b.Allocate(kJoints) : 0;
  // The wearable law sets its own force filter (sliding_mode.hpp, AdjustFeedforward).
  const ForceFilter force_filter =
      wearable
          ? AllocateForceFilter(&b, sm.wearable_force_cutoff_hz, sm.wearable_force_two_sample_mean)
          : AllocateForceFilter(&b, ff.force_cutoff_hz, ff.force_two_sample_mean);
  b.Finish();
  const Lin q = b.Measurement(0, kJoints), qd = b.Measurement(kJoints, kJoints);
  const Lin f = CuffForce(&b, force_filter, period_s);
  const Lin e = MatrixXd(model.jacobian.transpose()) * f;
  // The acceleration estimator (feedforward.hpp): a+ = a + alpha ((q' - q'_prev) / T - a).
  const double alpha = 1 - std::exp(-2 * kPi * ff.acceleration_cutoff_hz * period_s);
  const Lin acceleration =
      (1 - alpha) * b.State(est, kJoints) + (alpha / period_s) * (qd - b.State(prev, kJoints));
  b.SetNext(prev, qd);
  b.SetNext(est, acceleration);
  // The wearable law feeds forward its own inertia factor (sliding_mode.hpp, AdjustFeedforward).
  const double kappa = wearable ? sm.wearable_inertia_factor : ff.inertia_factor;
  Lin u = MatrixXd(model.gravity_gradient) * q + kappa * (MatrixXd(model.mass) * acceleration);
  if (ff.friction) u = u + Diagonal(ff.viscous_nms) * qd;
  Lin feedback = b.Zero(kJoints);
  if (smc) {
    // I+ = I + e T; the feedback is a1 I+ (the clamp is not reached at rest).
    const Lin next = b.State(integral, kJoints) + period_s * e;
    b.SetNext(integral, next);
    feedback = sm.alpha1 * next;
  } else {
    Lin integrated = e;
    if (wearable && sm.force_weighting_m > 0.0) {
      // The weak-direction boost is linear in f_c inside its clip and clamp.
      const auto weighting =
          model::ForceWeighting<double>::Make(sm.force_weighting_m, sm.force_weighting_damping_m);
      Eigen::Matrix<double, 5, 3> boost;
      const double probe = 1e-6;
      const model::Jacobian<double, 5> jacobian = model.jacobian;
      for (int r = 0; r < 3; ++r) {
        boost.col(r) = model::WeakDirectionBoost<double, 5>(
                           jacobian, Eigen::Vector3d(probe * Eigen::Vector3d::Unit(r)), weighting) /
                       probe;
      }
      integrated = integrated + MatrixXd(boost) * f;
    }
    const double scale = wearable ? sm.feedback_scale : 1.0;
    feedback = (sm.alpha1 * scale) * Operator(&b, op1, first, integrated);
    if (second_linear) {
      feedback = feedback + (sm.alpha2 * scale) * Operator(&b, op2, second, integrated);
    }
  }
  u = u + feedback;
  if (wearable) {
    // sat(s / phi) (K1 + K2 |s|^0.5 + K3^|s| - 1): slope K1 / phi at s = 0, K1 the gain at reset.
    const Lin s = e + feedback;
    const double slope =
        std::min(sm.wearable_k1_initial / sm.boundary_layer_nm, sm.force_gain_limit);
    u = u + slope * s;
    // Joint damping and the null-space damping, linear in q' at the pose.
    MatrixXd damping = sm.joint_damping_nms * MatrixXd::Identity(kJoints, kJoints);
    if (sm.force_weighting_m > 0.0 && sm.null_space_damping_nms > 0.0) {
      const auto weighting =
          model::ForceWeighting<double>::Make(sm.force_weighting_m, sm.force_weighting_damping_m);
      const model::Jacobian<double, 5> jacobian = model.jacobian;
      for (int c = 0; c < kJoints; ++c) {
        damping.col(c) += sm.null_space_damping_nms * model::NullSpaceVelocity<double, 5>(
                                                          jacobian, Vec5(Vec5::Unit(c)), weighting);
      }
    }
    u = u - damping * qd;
    *linearised = "full";
    char text[300];
    std::snprintf(
        text, sizeof text,
        "switching as min(K1/phi, limit) = %.4g N m per N m; the K2 and exponential terms "
        "have slope 0 at s = 0; the FIS's gains frozen at their initial values; the "
        "passivity layer's tank full (it scales nothing)",
        slope);
    *note = text;
  } else {
    *linearised = "partial";
    *note =
        "the switching term's sgn(s) has no linearisation (a relay: its chattering is a limit "
        "cycle, not a mode) and is left out; the surface's feedback and the model terms are in";
  }
  return b.Controller(u);
}

// M_v q''_r + B_v q'_r = e by explicit Euler (feedforward.hpp), states (position, velocity):
// returns q''_r of the tick and the updated position and velocity.
struct Reference {
  Lin acceleration, position, velocity;
};
Reference AdmittanceReference(Builder* b, int pos, int vel, const Lin& e, const Vec5& inertia,
                              const Vec5& damping, double period_s) {
  Reference r;
  const Lin velocity = b->State(vel, kJoints);
  r.acceleration = Diagonal(inertia.cwiseInverse()) * (e - Diagonal(damping) * velocity);
  r.velocity = velocity + period_s * r.acceleration;
  r.position = b->State(pos, kJoints) + period_s * r.velocity;
  b->SetNext(vel, r.velocity);
  b->SetNext(pos, r.position);
  return r;
}

LinearController Passivity(const control::ControllerParams<double, 5>& p,
                           const ModelLinearisation& model, double period_s) {
  const control::PassivityParams<double, 5>& pp = p.passivity;
  Builder b;
  const int pos = b.Allocate(kJoints), vel = b.Allocate(kJoints), theta = b.Allocate(kJoints);
  const ForceFilter force_filter =
      AllocateForceFilter(&b, p.feedforward.force_cutoff_hz, p.feedforward.force_two_sample_mean);
  b.Finish();
  const Lin q = b.Measurement(0, kJoints), qd = b.Measurement(kJoints, kJoints);
  const Lin e = MatrixXd(model.jacobian.transpose()) * CuffForce(&b, force_filter, period_s);
  const Reference r =
      AdmittanceReference(&b, pos, vel, e, pp.virtual_inertia, pp.virtual_damping, period_s);
  const Lin qd_r = r.velocity - pp.lambda * (q - r.position);
  const Lin qdd_r = r.acceleration - pp.lambda * (qd - r.velocity);
  const Lin s = qd - qd_r;
  const MatrixXd y0 = model.link_gravity;
  // Y(q, q', q'_r, q''_r) theta about rest, theta = 1: M q''_r + G'(q0) q + Y0 (theta - 1); the
  // C q'_r term is of second order.
  const Lin u = MatrixXd(model.mass) * qdd_r + MatrixXd(model.gravity_gradient) * q +
                y0 * b.State(theta, kJoints) + Diagonal(p.feedforward.viscous_nms) * qd_r -
                Diagonal(pp.damping * pp.joint_gain_scale) * s;
  // theta+ = theta - T Gamma Y^T s (the friction estimates' updates are of second order).
  b.SetNext(theta, b.State(theta, kJoints) - (period_s * pp.rate_links) * (y0.transpose() * s));
  return b.Controller(u);
}

LinearController Admittance(const control::ControllerParams<double, 5>& p,
                            const ModelLinearisation& model, double period_s) {
  const control::AdmittanceParams<double, 5>& ap = p.admittance;
  Builder b;
  const int pos = b.Allocate(kJoints), vel = b.Allocate(kJoints);
  const ForceFilter force_filter =
      AllocateForceFilter(&b, p.feedforward.force_cutoff_hz, p.feedforward.force_two_sample_mean);
  b.Finish();
  const Lin q = b.Measurement(0, kJoints), qd = b.Measurement(kJoints, kJoints);
  const Lin e = MatrixXd(model.jacobian.transpose()) * CuffForce(&b, force_filter, period_s);
  const Reference r =
      AdmittanceReference(&b, pos, vel, e, ap.virtual_inertia, ap.virtual_damping, period_s);
  const Lin u = MatrixXd(model.mass) * r.acceleration + MatrixXd(model.gravity_gradient) * q +
                Diagonal(p.feedforward.viscous_nms) * qd +
                Diagonal(ap.joint_gain_scale) *
                    (ap.stiffness * (r.position - q) + ap.damping * (r.velocity - qd));
  return b.Controller(u);
}

LinearController Gravity(const control::ControllerParams<double, 5>& p,
                         const ModelLinearisation& model) {
  Builder b;
  b.Finish();
  const Lin q = b.Measurement(0, kJoints), qd = b.Measurement(kJoints, kJoints);
  return b.Controller(MatrixXd(model.gravity_gradient) * q +
                      Diagonal(p.feedforward.viscous_nms) * qd);
}

std::string Number(double v) {
  if (!std::isfinite(v)) return "null";
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

MatrixXd ClosedLoopMatrix(const DiscretePlant& plant, const LinearController& controller,
                          int delay_ticks) {
  const auto np = static_cast<int>(plant.a.rows());
  const auto nu = static_cast<int>(plant.b.cols());
  const int nd = nu * delay_ticks;
  const auto nc = static_cast<int>(controller.a.rows());
  const int n = np + nd + nc;
  MatrixXd a = MatrixXd::Zero(n, n);
  a.topLeftCorner(np, np) = plant.a;
  // u(k) = C_c x_c + D_c C_y x_p
  MatrixXd u = MatrixXd::Zero(nu, n);
  u.leftCols(np) = controller.d * plant.c;
  if (nc > 0) u.rightCols(nc) = controller.c;
  if (delay_ticks == 0) {
    a.topRows(np) += plant.b * u;
  } else {
    a.block(0, np, np, nu) = plant.b;  // the oldest command is applied
    for (int i = 0; i + 1 < delay_ticks; ++i) {
      a.block(np + i * nu, np + (i + 1) * nu, nu, nu).setIdentity();
    }
    a.middleRows(np + nd - nu, nu) = u;
  }
  if (nc > 0) {
    a.block(np + nd, np + nd, nc, nc) = controller.a;
    a.block(np + nd, 0, nc, np) = controller.b * plant.c;
  }
  return a;
}

DiscretePlant DiscretiseZoh(const MatrixXd& a, const MatrixXd& b, const MatrixXd& c,
                            double period_s) {
  const auto n = a.rows(), m = b.cols();
  MatrixXd augmented = MatrixXd::Zero(n + m, n + m);
  augmented.topLeftCorner(n, n) = a * period_s;
  augmented.topRightCorner(n, m) = b * period_s;
  const MatrixXd e = augmented.exp();
  return {e.topLeftCorner(n, n), e.topRightCorner(n, m), c};
}

Mode ModeOf(std::complex<double> z, double period_s) {
  Mode m;
  m.z = z;
  if (std::abs(z) == 0.0) return m;  // infinitely fast
  const std::complex<double> s = std::log(z) / period_s;
  m.frequency_hz = std::abs(s.imag()) / (2 * kPi);
  m.damping_ratio = std::abs(s) > 0 ? -s.real() / std::abs(s) : 0.0;
  return m;
}

StabilityResult Analyse(const MatrixXd& closed_loop, double period_s) {
  StabilityResult r;
  const Eigen::EigenSolver<MatrixXd> solver(closed_loop, true);
  r.stable = solver.info() == Eigen::Success;
  bool any = false;
  Eigen::Index least = -1;
  for (Eigen::Index i = 0; i < solver.eigenvalues().size(); ++i) {
    const Mode m = ModeOf(solver.eigenvalues()[i], period_s);
    r.modes.push_back(m);
    const double radius = std::abs(m.z);
    r.spectral_radius = std::max(r.spectral_radius, radius);
    if (std::abs(m.z - 1.0) < kNeutral) {
      ++r.neutral_modes;
      continue;
    }
    r.stable = r.stable && radius < 1;
    const bool complex = std::abs(m.z.imag()) > 1e-12;
    if (radius >= 1) {
      const bool drift = !complex && m.z.real() > 0;
      r.drift = r.drift || drift;
      r.oscillation = r.oscillation || !drift;
    }
    if (complex && m.damping_ratio < r.oscillation_damping_ratio) {
      r.oscillation_damping_ratio = m.damping_ratio;
      r.oscillation_frequency_hz = m.frequency_hz;
    }
    if (!any || m.damping_ratio < r.min_damping_ratio) {
      r.min_damping_ratio = m.damping_ratio;
      r.frequency_hz = m.frequency_hz;
      least = i;
      any = true;
    }
  }
  if (least >= 0 && closed_loop.rows() >= 5) {
    const Eigen::VectorXd shape = solver.eigenvectors().col(least).head(5).cwiseAbs();
    const double largest = shape.maxCoeff();
    for (int j = 0; j < 5; ++j) r.mode_q.push_back(largest > 0 ? shape[j] / largest : 0.0);
  }
  return r;
}

DiscretePlant LinearisePlant(const Scenario& scenario, double period_s, int substeps) {
  plant::PlantParams<5> params = MakePlantParams(scenario);
  params.coulomb_nm.setZero();  // a relay about q' = 0: left out (stability.hpp)
  plant::Plant<5> plant(params);
  plant.Reset(scenario.q0, Vec5::Zero());
  const plant::PlantState<5> rest = plant.state();
  // Held at the pose by the true gravity torque: the linearisation is about an equilibrium.
  const Vec5 hold =
      model::InverseDynamics(params.chain, model::ComputeKinematics(params.chain, rest.q),
                             Vec5(Vec5::Zero()), Vec5(Vec5::Zero()));
  constexpr int kStates = 16;
  const auto pack = [](const plant::PlantState<5>& s) {
    Eigen::Matrix<double, kStates, 1> x;
    x << s.q, s.qd, s.hand_position, s.hand_velocity;
    return x;
  };
  const auto unpack = [](const Eigen::Matrix<double, kStates, 1>& x) {
    plant::PlantState<5> s;
    s.q = x.segment<5>(0);
    s.qd = x.segment<5>(5);
    s.hand_position = x.segment<3>(10);
    s.hand_velocity = x.segment<3>(13);
    return s;
  };
  const auto step = [&](const Eigen::Matrix<double, kStates, 1>& x, const Vec5& tau) {
    plant.set_state(unpack(x));
    plant.Advance(tau, {}, period_s, substeps);
    return pack(plant.state());
  };
  const auto measure = [&](const Eigen::Matrix<double, kStates, 1>& x) {
    plant.set_state(unpack(x));
    Eigen::Matrix<double, kMeasurements, 1> y;
    y << plant.state().q, plant.state().qd, plant.CuffForce();
    return y;
  };
  const Eigen::Matrix<double, kStates, 1> x0 = pack(rest);
  DiscretePlant d;
  d.a = MatrixXd::Zero(kStates, kStates);
  d.b = MatrixXd::Zero(kStates, kJoints);
  d.c = MatrixXd::Zero(kMeasurements, kStates);
  const double h = 1e-6;
  for (int i = 0; i < kStates; ++i) {
    Eigen::Matrix<double, kStates, 1> up = x0, down = x0;
    up[i] += h;
    down[i] -= h;
    d.a.col(i) = (step(up, hold) - step(down, hold)) / (2 * h);
    d.c.col(i) = (measure(up) - measure(down)) / (2 * h);
  }
  for (int i = 0; i < kJoints; ++i) {
    Vec5 up = hold, down = hold;
    up[i] += h;
    down[i] -= h;
    d.b.col(i) = (step(x0, up) - step(x0, down)) / (2 * h);
  }
  return d;
}

LinearController LineariseController(ControllerKind kind,
                                     const control::ControllerParams<double, 5>& params,
                                     const Vec5& q0, double period_s, std::string* linearised,
                                     std::string* note) {
  const ModelLinearisation model = LineariseModel(q0);
  switch (kind) {
    case ControllerKind::kSmc:
    case ControllerKind::kFitsmc:
    case ControllerKind::kAfitsmc:
    case ControllerKind::kAfitsmcPaper:
      return SlidingMode(kind, params, model, period_s, linearised, note);
    case ControllerKind::kPassivity:
      *linearised = "full";
      *note =
          "Slotine-Li about rest: the link scales' adaptation in (Y at rest is each link's "
          "gravity), the friction estimates' (of second order) and the Coulomb term out";
      return Passivity(params, model, period_s);
    case ControllerKind::kAdmittance:
      *linearised = "full";
      *note = "viscous compensation in, Coulomb compensation out";
      return Admittance(params, model, period_s);
    case ControllerKind::kGravity:
      *linearised = "full";
      *note = "G'(q0) and viscous compensation; Coulomb compensation out";
      return Gravity(params, model);
    case ControllerKind::kAfsmc:
      break;
  }
  *linearised = "none";
  *note = "not linearised: its fuzzy sliding-mode law has no linear part written here";
  return {};
}

StabilityResult AnalyseStability(const Scenario& scenario, ControllerKind kind,
                                 const control::ControllerParams<double, 5>& params) {
  const double period_s = app::LoopConfig{}.period_us * 1e-6;
  std::string linearised, note;
  const LinearController controller =
      LineariseController(kind, params, scenario.q0, period_s, &linearised, &note);
  StabilityResult r;
  if (linearised != "none") {
    // One tick of pure delay: tick k's command is sent in tick k+1 and held to t(k+2).
    r = Analyse(ClosedLoopMatrix(LinearisePlant(scenario, period_s), controller, 1), period_s);
  }
  r.controller = control::ControllerName(kind);
  r.linearised = linearised;
  r.note = note;
  return r;
}

std::string StabilityJson(const StabilityResult& r, bool modes) {
  if (r.linearised == "none") {
    return "{\"linearised\": \"none\", \"note\": " + Quoted(r.note) + "}";
  }
  std::string out = std::string("{\"stable\": ") + (r.stable ? "true" : "false") +
                    ", \"min_damping_ratio\": " + Number(r.min_damping_ratio) +
                    ", \"frequency_hz\": " + Number(r.frequency_hz) +
                    ", \"spectral_radius\": " + Number(r.spectral_radius) +
                    ", \"neutral_modes\": " + std::to_string(r.neutral_modes) +
                    ", \"drift\": " + (r.drift ? "true" : "false") +
                    ", \"oscillation\": " + (r.oscillation ? "true" : "false") +
                    ", \"oscillation_damping_ratio\": " + Number(r.oscillation_damping_ratio) +
                    ", \"oscillation_frequency_hz\": " + Number(r.oscillation_frequency_hz) +
                    ", \"linearised\": " + Quoted(r.linearised);
  if (modes) {
    out += ", \"mode_q\": [";
    for (std::size_t j = 0; j < r.mode_q.size(); ++j)
      out += (j > 0 ? ", " : "") + Number(r.mode_q[j]);
    out += "], \"note\": " + Quoted(r.note) + ", \"eigenvalues\": [";
    for (std::size_t i = 0; i < r.modes.size(); ++i) {
      out += (i > 0 ? ", [" : "[") + Number(r.modes[i].z.real()) + ", " +
             Number(r.modes[i].z.imag()) + "]";
    }
    out += "]";
  }
  return out + "}";
}

}  // namespace exo::study
