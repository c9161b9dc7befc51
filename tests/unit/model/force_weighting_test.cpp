// SPDX-License-Identifier: MIT
// The weak-direction boost of the cuff force against its definition through Eigen's SVD (an
// independent computation), the 3x3 solve against Eigen's LDLT, and float and Q11.20 against
// double with their stated bounds.
#include "exo/model/force_weighting.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <catch2/catch.hpp>
#include <random>

#include "exo/core/fixed.hpp"
#include "exo/model/exo_model.hpp"

namespace em = exo::model;
using Vec5 = Eigen::Matrix<double, 5, 1>;

namespace {

constexpr double kMu = 0.2;  // the wearable AFITSMC's defaults [m]
constexpr double kLambda = 0.02;

// J^T f + boost by the SVD: sum over singular triples of u_k . f sigma_k (sigma^2 + mu^2) /
// (sigma^2 + lambda^2) v_k.
Vec5 WeightedBySvd(const em::Jacobian<double, 5>& j, const Eigen::Vector3d& f, double mu,
                   double lambda) {
  const Eigen::JacobiSVD<Eigen::Matrix<double, 3, 5>> svd(
      j, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Vec5 out = Vec5::Zero();
  for (int k = 0; k < 3; ++k) {
    const double s = svd.singularValues()[k];
    out += svd.matrixV().col(k) *
           (svd.matrixU().col(k).dot(f) * s * (s * s + mu * mu) / (s * s + lambda * lambda));
  }
  return out;
}

struct Sample {
  em::Jacobian<double, 5> jacobian;
  Eigen::Vector3d force;
};

// Poses over the joints' whole range, some of them with the elbow nearly straight (the weak
// direction along the arm), and cuff forces up to `force_n` per axis.
std::vector<Sample> Samples(int count, std::uint64_t seed, double force_n) {
  const auto chain = em::MakeExoChain<double>();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-2.0, 2.0), near_straight(-0.05, 0.05),
      force(-force_n, force_n);
  std::vector<Sample> samples;
  for (int n = 0; n < count; ++n) {
    Vec5 q;
    for (int i = 0; i < 5; ++i) {
      q[i] = angle(rng);
    }
    if (n % 4 == 0) {
      q[3] = near_straight(rng);
    }
    const auto kin = em::ComputeKinematics(chain, q);
    samples.push_back({em::ToolJacobian(kin), Eigen::Vector3d(force(rng), force(rng), force(rng))});
  }
  return samples;
}

// The worst |boost - boost in double| / |f| [m] over the samples.
template <typename Scalar>
double WorstErrorAgainstDouble(const std::vector<Sample>& samples) {
  const auto weighting = em::ForceWeighting<Scalar>::Make(kMu, kLambda);
  const auto exact_weighting = em::ForceWeighting<double>::Make(kMu, kLambda);
  double worst = 0;
  for (const auto& s : samples) {
    const Vec5 exact = em::WeakDirectionBoost(s.jacobian, s.force, exact_weighting);
    const Eigen::Matrix<Scalar, 5, 1> got =
        em::WeakDirectionBoost(em::Jacobian<Scalar, 5>(s.jacobian.template cast<Scalar>()),
                               em::Vector3<Scalar>(s.force.template cast<Scalar>()), weighting);
    worst = std::max(worst,
                     (got.template cast<double>() - exact).cwiseAbs().maxCoeff() / s.force.norm());
  }
  return worst;
}

}  // namespace

TEST_CASE("the 3x3 solve equals Eigen's LDLT on positive definite matrices", "[unit][model]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0;
  for (int n = 0; n < 2000; ++n) {
    Eigen::Matrix3d b;
    for (int k = 0; k < 9; ++k) {
      b(k) = u(rng);
    }
    // Condition numbers up to about 1e5, as J J^T + lambda^2 I near a singular pose.
    const Eigen::Matrix3d a = b * b.transpose() + 1e-4 * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d rhs(u(rng), u(rng), u(rng));
    const Eigen::Vector3d expected = a.ldlt().solve(rhs);
    const Eigen::Vector3d got = em::SolveSymmetricPositive3(a, rhs);
    worst = std::max(worst, (got - expected).norm() / expected.norm());
  }
  INFO("worst relative difference " << worst);
  CHECK(worst < 1e-9);
}

TEST_CASE("e plus the weak-direction boost raises each singular direction as its definition",
          "[unit][model]") {
  const auto weighting = em::ForceWeighting<double>::Make(kMu, kLambda);
  double worst = 0;
  for (const auto& s : Samples(1000, 1, em::kWeightedForceRangeN)) {
    const Vec5 weighted =
        s.jacobian.transpose() * s.force + em::WeakDirectionBoost(s.jacobian, s.force, weighting);
    const Vec5 expected = WeightedBySvd(s.jacobian, s.force, kMu, kLambda);
    worst = std::max(worst, (weighted - expected).cwiseAbs().maxCoeff() /
                                std::max(expected.cwiseAbs().maxCoeff(), 1e-9));
  }
  INFO("worst relative difference " << worst);
  CHECK(worst < 1e-10);

  // At a singular Jacobian (rank 2) nothing can be seen along the lost direction: the boost
  // stays bounded (it is zero there) instead of dividing by a vanishing singular value.
  em::Jacobian<double, 5> rank_two = em::Jacobian<double, 5>::Zero();
  rank_two(0, 0) = 0.4;
  rank_two(1, 1) = 0.3;
  rank_two(0, 2) = 0.1;
  const Eigen::Vector3d lost(0, 0, 1);
  CHECK(em::WeakDirectionBoost(rank_two, lost, weighting).norm() < 1e-12);

  // s1's start pose, elbow nearly straight: a push along the weakest direction gives a tenth of
  // the joint torque of a push across the arm; the boost raises it by the definition's factor
  // and leaves the strongest direction nearly as it is.
  const auto chain = em::MakeExoChain<double>();
  const auto kin = em::ComputeKinematics(chain, Vec5(0.4, 0.4, -0.1, -0.1, 0.1));
  const auto j = em::ToolJacobian(kin);
  const Eigen::JacobiSVD<Eigen::Matrix<double, 3, 5>> svd(j, Eigen::ComputeFullU);
  const Eigen::Vector3d sigma = svd.singularValues();
  INFO("singular values " << sigma.transpose() << " m/rad");
  REQUIRE(sigma[2] < 0.1 * sigma[0]);
  const auto gain = [&](const Eigen::Vector3d& f) {
    return (j.transpose() * f + em::WeakDirectionBoost(j, f, weighting)).norm() /
           (j.transpose() * f).norm();
  };
  const auto expected = [](double s) { return (s * s + kMu * kMu) / (s * s + kLambda * kLambda); };
  CHECK(gain(svd.matrixU().col(2)) == Approx(expected(sigma[2])));
  CHECK(gain(svd.matrixU().col(2)) > 5.0);
  CHECK(gain(svd.matrixU().col(0)) == Approx(expected(sigma[0])));
  CHECK(gain(svd.matrixU().col(0)) < 1.1);
}

TEST_CASE("the boost in float and Q11.20 is within its bound of double", "[unit][model]") {
  const auto samples = Samples(1000, 2, 10.0);
  // Per newton of cuff force. The solve's smallest pivot is about lambda^2 / (mu^2 - lambda^2)
  // = 0.01 and carries the rounding of the scaled J J^T: a few ulp in float, a few LSB (3e-6)
  // in Q11.20, i.e. 3e-4 of it, and the weak component of the solution (up to 100 / N) and the
  // boost with it inherit that relative error: the boost along the weak direction is at most
  // mu^2 / (2 lambda) = 1 m per N, so 3e-4 m in Q11.20 from the pivot alone, with the other
  // products' rounding on top: bound 2e-3 m, 3e-5 m in float. The controller clamps the boost
  // to 0.05 N m; at the s1-s3 forces (< 0.5 N) the Q11.20 error is under 1e-3 N m, a tenth of
  // the sensor's noise per joint.
  const double worst_float = WorstErrorAgainstDouble<float>(samples);
  const double worst_fixed = WorstErrorAgainstDouble<exo::Q20>(samples);
  INFO("float " << worst_float << " m, Q11.20 " << worst_fixed << " m");
  CHECK(worst_float < 3e-5);
  CHECK(worst_fixed < 2e-3);

  // Up to the supervisor's 50 N limit the clipped force keeps Q11.20 inside its range: the same
  // bound, where an overflow would give an error of the boost's own size.
  const double worst_fixed_large = WorstErrorAgainstDouble<exo::Q20>(Samples(1000, 3, 50.0));
  INFO("Q11.20 up to 50 N " << worst_fixed_large << " m");
  CHECK(worst_fixed_large < 2e-3);
}

TEST_CASE("the boost clips the force to its range per axis", "[unit][model]") {
  const auto chain = em::MakeExoChain<double>();
  const auto j = em::ToolJacobian(em::ComputeKinematics(chain, Vec5(0.4, 0.4, -0.1, -0.1, 0.1)));
  const auto weighting = em::ForceWeighting<double>::Make(kMu, kLambda);
  const double range = em::kWeightedForceRangeN;
  CHECK((em::WeakDirectionBoost(j, Eigen::Vector3d(40.0, -range, 3.0), weighting) -
         em::WeakDirectionBoost(j, Eigen::Vector3d(range, -50.0, 3.0), weighting))
            .norm() < 1e-12);
  CHECK((em::WeakDirectionBoost(j, Eigen::Vector3d(3.0, 0, 0), weighting) -
         em::WeakDirectionBoost(j, Eigen::Vector3d(6.0, 0, 0), weighting) * 0.5)
            .norm() < 1e-12);
}

// The controller limits the boost per joint by scaling it as a whole: clamping each joint's share
// on its own would turn the boost away from the direction the weighting chose.
TEST_CASE("the boost's limit scales it as a whole and keeps its direction", "[unit][model]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int rotated_by_clamping = 0;
  for (int n = 0; n < 1000; ++n) {
    Vec5 boost;
    for (int i = 0; i < 5; ++i) {
      boost[i] = 0.2 * unit(rng);
    }
    const double bound = 0.05;
    const Vec5 limited = em::ScaledWithin(boost, bound);
    REQUIRE(limited.cwiseAbs().maxCoeff() <= bound + 1e-15);
    REQUIRE(limited.normalized().dot(boost.normalized()) > 1.0 - 1e-12);
    if (boost.cwiseAbs().maxCoeff() <= bound) {
      REQUIRE((limited - boost).norm() == 0.0);
    }
    // The per-joint clamp this replaced: a test of the direction catches it.
    const Vec5 clamped = boost.cwiseMax(-bound).cwiseMin(bound);
    rotated_by_clamping += clamped.normalized().dot(boost.normalized()) < 0.999 ? 1 : 0;
  }
  CHECK(rotated_by_clamping > 500);
}

// The null-space damping acts on the joint motion the cuff does not move with: the cuff's
// velocity of what it returns is zero (up to the damping lambda), and a motion the cuff makes
// fully (q' = J^T x away from a singularity) is left almost untouched.
TEST_CASE("the null-space velocity moves the cuff by at most lambda's share", "[unit][model]") {
  const auto chain = em::MakeExoChain<double>();
  const auto weighting = em::ForceWeighting<double>::Make(kMu, kLambda);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int n = 0; n < 200; ++n) {
    const Vec5 q(unit(rng), unit(rng), unit(rng), unit(rng) - 1.0, unit(rng));
    const auto j = em::ToolJacobian(em::ComputeKinematics(chain, q));
    Vec5 qd;
    for (int i = 0; i < 5; ++i) {
      qd[i] = unit(rng);
    }
    const Vec5 null = em::NullSpaceVelocity(j, qd, weighting);
    // J null = lambda^2 (J J^T + lambda^2 I)^-1 J q': at most |J q'| in size, and far less along
    // the directions whose singular value is well above lambda.
    const Eigen::Matrix3d gram =
        j * j.transpose() + kLambda * kLambda * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d expected = kLambda * kLambda * gram.ldlt().solve(j * qd);
    REQUIRE((j * null - expected).norm() < 1e-9);
    const Eigen::Vector3d x(unit(rng), unit(rng), unit(rng));
    const Vec5 cuff_motion = j.transpose() * x;
    const Vec5 residue = em::NullSpaceVelocity(j, cuff_motion, weighting);
    Eigen::JacobiSVD<Eigen::Matrix<double, 3, 5>> svd(j);
    const double weakest = svd.singularValues()[2];
    const double sigma2 = weakest * weakest;
    // Along a singular direction the residue is lambda^2 / (sigma^2 + lambda^2) of the motion.
    REQUIRE(residue.norm() <=
            kLambda * kLambda / (sigma2 + kLambda * kLambda) * cuff_motion.norm() + 1e-9);
  }
}
