// The AIDA model maths: soft value iteration, EFE, the belief filter, and the hand-derived adjoints of the
// batched objective, each against theory or an independent oracle.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "models/aida_objective.h"
#include "models/aida_plan.h"
#include "models/aida_reference.h"
#include "test_util/probability_checks.h"

namespace aida::models {
namespace {

Eigen::VectorXd RandomVector(Eigen::Index n, std::mt19937_64& rng, double sd = 1.0) {
  std::normal_distribution<double> normal(0.0, sd);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = normal(rng);
  return v;
}

std::vector<Eigen::MatrixXd> RandomTransitions(int S, int A, std::mt19937_64& rng) {
  std::vector<Eigen::MatrixXd> t;
  for (int a = 0; a < A; ++a) {
    Eigen::MatrixXd logits = Eigen::Map<const Eigen::MatrixXd>(RandomVector(S * S, rng, 1.5).data(), S, S);
    t.push_back(RowSoftmax<double>(logits));
  }
  return t;
}

// Random parameters with means spread over the data and moderately sized covariances.
Eigen::VectorXd RandomTheta(const AidaLayout& layout, std::mt19937_64& rng) {
  Eigen::VectorXd theta = RandomVector(layout.num_parameters(), rng, 0.5);
  theta.segment(layout.mean_offset(), static_cast<Eigen::Index>(layout.num_states) * layout.obs_dim) *= 2.0;
  if (layout.has_flow()) theta.tail(layout.num_flow()) *= 0.4;
  return theta;
}

std::vector<AidaSequence> RandomSequences(const AidaLayout& layout, int count, std::mt19937_64& rng) {
  std::vector<AidaSequence> sequences;
  for (int e = 0; e < count; ++e) {
    AidaSequence s;
    const int steps = 3 + static_cast<int>(rng() % 6);
    s.observations = Eigen::Map<const Eigen::MatrixXd>(RandomVector(layout.obs_dim * steps, rng, 1.2).data(), layout.obs_dim, steps);
    for (int t = 0; t < steps; ++t) s.actions.push_back(static_cast<int>(rng() % layout.num_actions));
    sequences.push_back(std::move(s));
  }
  return sequences;
}

std::vector<int> AllIndices(int n) {
  std::vector<int> v(n);
  for (int i = 0; i < n; ++i) v[i] = i;
  return v;
}

// --- Soft value iteration ---------------------------------------------------------------------------

TEST(SoftBellmanBackup, IsANonExpansionInTheSupNorm) {
  // With stochastic T and no discount, |B Q - B Q'|_inf <= |Q - Q'|_inf (log-sum-exp is 1-Lipschitz in the
  // sup norm and T averages); checked on random pairs.
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const int S = 2 + trial % 5, A = 2 + trial % 4;
    const auto t = RandomTransitions(S, A, rng);
    const Eigen::MatrixXd r = Eigen::Map<const Eigen::MatrixXd>(RandomVector(S * A, rng).data(), S, A);
    const Eigen::MatrixXd q1 = Eigen::Map<const Eigen::MatrixXd>(RandomVector(S * A, rng, 3).data(), S, A);
    const Eigen::MatrixXd q2 = Eigen::Map<const Eigen::MatrixXd>(RandomVector(S * A, rng, 3).data(), S, A);
    const double before = (q1 - q2).cwiseAbs().maxCoeff();
    const double after = (SoftBellmanBackup<double>(t, r, q1) - SoftBellmanBackup<double>(t, r, q2)).cwiseAbs().maxCoeff();
    EXPECT_LE(after, before * (1 + 1e-12));
  }
}

TEST(SoftMaxOverActions, ApproachesTheHardMaxAsTheTemperatureVanishes) {
  // alpha log sum exp(Q / alpha) lies in [max Q, max Q + alpha log A].
  const Eigen::MatrixXd q = (Eigen::MatrixXd(2, 3) << 1.0, 2.5, -1.0, 0.3, 0.2, 0.1).finished();
  for (double alpha : {1.0, 0.1, 0.01, 0.001}) {
    const Eigen::VectorXd v = alpha * SoftMaxOverActions<double>(q / alpha);
    for (int s = 0; s < 2; ++s) {
      EXPECT_GE(v[s], q.row(s).maxCoeff() - 1e-12);
      EXPECT_LE(v[s], q.row(s).maxCoeff() + alpha * std::log(3.0) + 1e-12);
    }
  }
}

TEST(LogPolicy, UniformQGivesTheUniformPolicy) {
  const Eigen::MatrixXd q1 = Eigen::MatrixXd::Constant(4, 5, -2.7);
  const Eigen::VectorXd b = (Eigen::VectorXd(4) << 0.1, 0.2, 0.3, 0.4).finished();
  const Eigen::VectorXd pi = LogPolicy<double>(q1, b).array().exp().matrix();
  for (int a = 0; a < 5; ++a) EXPECT_NEAR(pi[a], 0.2, 1e-15);
}

TEST(SoftValueIteration, MatchesNestedEnumerationOnAThreeStateTwoActionHorizonThreeModel) {
  std::mt19937_64 rng(5);
  const int S = 3, A = 2;
  const auto t = RandomTransitions(S, A, rng);
  const Eigen::MatrixXd r = Eigen::Map<const Eigen::MatrixXd>(RandomVector(S * A, rng).data(), S, A);
  // Q_1(s,a) = r(s,a) + sum_s' T log sum_a' exp( r(s',a') + sum_s'' T log sum_a'' exp r(s'',a'') ), written
  // out as explicit loops over every state and action of the three steps.
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) {
      double q = r(s, a);
      for (int s1 = 0; s1 < S; ++s1) {
        double sum1 = 0;
        for (int a1 = 0; a1 < A; ++a1) {
          double q2 = r(s1, a1);
          for (int s2 = 0; s2 < S; ++s2) {
            double sum2 = 0;
            for (int a2 = 0; a2 < A; ++a2) sum2 += std::exp(r(s2, a2));
            q2 += t[a1](s1, s2) * std::log(sum2);
          }
          sum1 += std::exp(q2);
        }
        q += t[a](s, s1) * std::log(sum1);
      }
      EXPECT_NEAR(SoftValueIteration<double>(t, r, 3)(s, a), q, 1e-12) << s << "," << a;
    }
  }
}

// --- Expected free energy ---------------------------------------------------------------------------

TEST(EfeRisk, IsTheKlDivergenceAndVanishesAtThePreference) {
  const Eigen::VectorXd pref = (Eigen::VectorXd(2) << 0.25, 0.75).finished();
  std::vector<Eigen::MatrixXd> t = {(Eigen::MatrixXd(2, 2) << 0.25, 0.75, 0.9, 0.1).finished()};
  const Eigen::MatrixXd risk = EfeRisk<double>(t, pref.array().log().matrix());
  EXPECT_NEAR(risk(0, 0), 0.0, 1e-15);
  EXPECT_NEAR(risk(1, 0), 0.9 * std::log(0.9 / 0.25) + 0.1 * std::log(0.1 / 0.75), 1e-15);
}

TEST(EfeAmbiguity, IsTheExpectedGaussianEntropy) {
  // H(N(mu, Sigma)) = 1/2 log det(2 pi e Sigma), computed from the determinant of Sigma = L L^T.
  AidaLayout layout;
  layout.num_states = 2;
  layout.num_actions = 1;
  std::mt19937_64 rng(2);
  const Eigen::VectorXd theta = RandomTheta(layout, rng);
  const AidaComponents<double> c = UnpackAida(layout, theta.data());
  const Eigen::VectorXd h = StateEntropies(c);
  for (int s = 0; s < 2; ++s) {
    const Eigen::MatrixXd sigma = c.cholesky[s] * c.cholesky[s].transpose();
    EXPECT_NEAR(h[s], 0.5 * std::log(std::pow(2 * M_PI * M_E, 3) * sigma.determinant()), 1e-12);
  }
  const Eigen::MatrixXd amb = EfeAmbiguity<double>(c.transition, h);
  EXPECT_NEAR(amb(0, 0), c.transition[0](0, 0) * h[0] + c.transition[0](0, 1) * h[1], 1e-14);
}

TEST(AidaPolicy, PrefersActionsThatLeadToThePreferredState) {
  // Sign test over random two-state models with state 1 preferred (P~(1) = p1 > 1/2) and equal observation
  // entropies, where action 1 reaches state 1 with probability q1 and action 0 with q0 < q1 <= p1. The risk
  // KL(q || P~) of a binary next-state distribution decreases in q below p1 (at q = p1 it is 0: the agent
  // matches its preference rather than maximising it), and with state-independent rows the future is the
  // same after either action, so the policy must favour action 1 in every belief.
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  int favoured = 0, trials = 500;
  for (int trial = 0; trial < trials; ++trial) {
    const double p1 = 0.6 + 0.39 * u(rng);
    const double to1_a0 = p1 * u(rng), to1_a1 = to1_a0 + (p1 - to1_a0) * u(rng);
    std::vector<Eigen::MatrixXd> t(2, Eigen::MatrixXd(2, 2));
    for (int s = 0; s < 2; ++s) {
      t[0].row(s) << 1 - to1_a0, to1_a0;
      t[1].row(s) << 1 - to1_a1, to1_a1;
    }
    const Eigen::VectorXd log_pref = (Eigen::VectorXd(2) << std::log(1 - p1), std::log(p1)).finished();
    const Eigen::MatrixXd q1 = SoftValueIteration<double>(t, EfeReward<double>(t, log_pref, Eigen::VectorXd::Constant(2, 1.3)), 10);
    const double b0 = u(rng);
    const Eigen::VectorXd pi = LogPolicy<double>(q1, (Eigen::VectorXd(2) << b0, 1 - b0).finished()).array().exp().matrix();
    favoured += pi[1] > pi[0];
  }
  EXPECT_EQ(favoured, trials);
}

// --- Belief filter ----------------------------------------------------------------------------------

TEST(BeliefFilter, MatchesBayesByEnumeratingEveryStatePath) {
  std::mt19937_64 rng(23);
  const int S = 3, A = 2, T = 4;
  const auto tr = RandomTransitions(S, A, rng);
  const Eigen::VectorXd log_prior = LogSoftmax<double>(RandomVector(S, rng));
  std::vector<Eigen::VectorXd> ll;
  std::vector<int> actions;
  for (int t = 0; t < T; ++t) {
    ll.push_back(RandomVector(S, rng, 2.0));
    actions.push_back(static_cast<int>(rng() % A));
  }
  // Filter.
  Eigen::VectorXd log_b;
  double log_evidence = 0;
  for (int t = 0; t < T; ++t) {
    const Eigen::VectorXd pred = t == 0 ? log_prior : PredictLogBelief<double>(tr[actions[t - 1]], log_b);
    log_evidence += UpdateLogBelief<double>(ll[t], pred, log_b);
  }
  // Enumeration of all S^T paths: p(s_0..s_T-1, o) = p_0(s_0) prod O(o_t|s_t) prod T[a_t-1](s_t|s_t-1).
  Eigen::VectorXd joint_last = Eigen::VectorXd::Zero(S);
  int paths = 1;
  for (int t = 0; t < T; ++t) paths *= S;
  for (int code = 0; code < paths; ++code) {
    std::vector<int> s(T);
    for (int t = 0, c = code; t < T; ++t, c /= S) s[t] = c % S;
    double p = std::exp(log_prior[s[0]] + ll[0][s[0]]);
    for (int t = 1; t < T; ++t) p *= tr[actions[t - 1]](s[t - 1], s[t]) * std::exp(ll[t][s[t]]);
    joint_last[s[T - 1]] += p;
  }
  EXPECT_NEAR(log_evidence, std::log(joint_last.sum()), 1e-12);
  const Eigen::VectorXd posterior = joint_last / joint_last.sum();
  for (int s = 0; s < S; ++s) EXPECT_NEAR(std::exp(log_b[s]), posterior[s], 1e-12);
  EXPECT_TRUE(testing::IsProbabilityVector(log_b.array().exp().matrix(), 1e-12));
}

TEST(BeliefFilter, AnUninformativeObservationLeavesThePredictionUnchanged) {
  std::mt19937_64 rng(29);
  const auto tr = RandomTransitions(4, 1, rng);
  const Eigen::VectorXd log_b = LogSoftmax<double>(RandomVector(4, rng));
  const Eigen::VectorXd pred = PredictLogBelief<double>(tr[0], log_b);
  Eigen::VectorXd post;
  const double log_sigma = UpdateLogBelief<double>(Eigen::VectorXd::Constant(4, -3.2), pred, post);
  EXPECT_NEAR(log_sigma, -3.2, 1e-14);
  for (int s = 0; s < 4; ++s) EXPECT_NEAR(post[s], pred[s], 1e-14);
}

// --- Plan and batched objective ---------------------------------------------------------------------

struct LayoutCase {
  CovarianceType covariance;
  int flow_hidden;
  int prediction_steps = 0;  // with the k-step prediction term (weight 0.3) when > 0
  int num_states = 4;        // 10, 20 and 30 run the filter's fixed-size kernels, others the general loop
};

class AidaGradient : public ::testing::TestWithParam<LayoutCase> {
 protected:
  AidaLayout MakeLayout() const {
    AidaLayout layout;
    layout.num_states = GetParam().num_states;
    layout.num_actions = 3;
    layout.obs_dim = 3;
    layout.horizon = 5;
    layout.covariance = GetParam().covariance;
    layout.flow_hidden = GetParam().flow_hidden;
    return layout;
  }
  AidaObjectiveWeights Weights(double lambda) const {
    return {lambda, GetParam().prediction_steps, GetParam().prediction_steps > 0 ? 0.3 : 0.0};
  }
};

TEST_P(AidaGradient, PlanIsStochasticAndItsQuadraticFormIsTheGaussianDensity) {
  const AidaLayout layout = MakeLayout();
  std::mt19937_64 rng(31);
  const Eigen::VectorXd theta = RandomTheta(layout, rng);
  AidaPlan plan;
  ComputePlan(layout, theta.data(), plan);
  for (const auto& t : plan.transition) EXPECT_TRUE(testing::IsRowStochastic(t, 1e-12));
  EXPECT_TRUE(testing::IsProbabilityVector(plan.initial, 1e-12));
  const AidaComponents<double> c = UnpackAida(layout, theta.data());
  EXPECT_LT((plan.q1() - PlanQ1(layout, c)).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::VectorXd x = RandomVector(3, rng);
  Eigen::VectorXd phi(NumQuadraticFeatures(3));
  QuadraticFeatures(x, phi);
  for (int s = 0; s < layout.num_states; ++s) {
    EXPECT_NEAR(plan.quadratic.row(s).dot(phi), GaussianLogDensity<double>(c.cholesky[s], c.means.col(s), x), 1e-11);
  }
}

TEST_P(AidaGradient, BatchedObjectiveEqualsTheReferenceRecursion) {
  const AidaLayout layout = MakeLayout();
  std::mt19937_64 rng(37);
  const Eigen::VectorXd theta = RandomTheta(layout, rng);
  const auto sequences = RandomSequences(layout, 6, rng);
  AidaObjective objective(layout, Weights(0.7));
  const AidaObjectiveValue v = objective.Evaluate(theta, MakeAidaBatch(sequences, AllIndices(6), layout.num_actions), nullptr);
  EXPECT_NEAR(v.objective(Weights(0.7)), AidaReferenceObjective<double>(layout, theta.data(), sequences, Weights(0.7)), 1e-10);
  EXPECT_EQ(v.prediction_log_likelihood != 0, GetParam().prediction_steps > 0);
}

// Central differences of the reference objective: h = 1e-5, truncation ~h^2 |J'''| ~ 1e-9 for these sizes.
constexpr double kFdStep = 1e-5, kFdTolerance = 2e-6;

TEST_P(AidaGradient, AdjointMatchesCentralDifferencesInEveryBlock) {
  const AidaLayout layout = MakeLayout();
  std::mt19937_64 rng(41);
  const Eigen::VectorXd theta = RandomTheta(layout, rng);
  const auto sequences = RandomSequences(layout, 5, rng);
  AidaObjective objective(layout, Weights(1.0));
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(theta.size());
  objective.Evaluate(theta, MakeAidaBatch(sequences, AllIndices(5), layout.num_actions), &gradient);
  Eigen::VectorXd perturbed = theta;
  for (Eigen::Index k = 0; k < theta.size(); ++k) {
    perturbed[k] = theta[k] + kFdStep;
    const double up = AidaReferenceObjective<double>(layout, perturbed.data(), sequences, Weights(1.0));
    perturbed[k] = theta[k] - kFdStep;
    const double down = AidaReferenceObjective<double>(layout, perturbed.data(), sequences, Weights(1.0));
    perturbed[k] = theta[k];
    EXPECT_NEAR(gradient[k], (up - down) / (2 * kFdStep), kFdTolerance * std::max(1.0, std::abs(gradient[k]))) << "parameter " << k;
  }
}

// One forward pass of the templated reference with Jet<double,1> seeded along u gives dJ/dtheta . u exactly.
double DirectionalJet(const AidaLayout& layout, const Eigen::VectorXd& theta, const Eigen::VectorXd& u,
                      const std::vector<AidaSequence>& sequences, const AidaObjectiveWeights& weights) {
  using Jet = ceres::Jet<double, 1>;
  std::vector<Jet> t(theta.size());
  for (Eigen::Index k = 0; k < theta.size(); ++k) {
    t[k] = Jet(theta[k]);
    t[k].v[0] = u[k];
  }
  return AidaReferenceObjective<Jet>(layout, t.data(), sequences, weights).v[0];
}

TEST_P(AidaGradient, AdjointMatchesADirectionalJetPass) {
  const AidaLayout layout = MakeLayout();
  std::mt19937_64 rng(43);
  const auto sequences = RandomSequences(layout, 7, rng);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd theta = RandomTheta(layout, rng), u = RandomVector(theta.size(), rng);
    AidaObjective objective(layout, Weights(0.5));
    Eigen::VectorXd gradient = Eigen::VectorXd::Zero(theta.size());
    objective.Evaluate(theta, MakeAidaBatch(sequences, AllIndices(7), layout.num_actions), &gradient);
    const double jet = DirectionalJet(layout, theta, u, sequences, Weights(0.5));
    EXPECT_NEAR(gradient.dot(u), jet, 1e-9 * std::max(1.0, std::abs(jet)));
  }
}

TEST_P(AidaGradient, TheChecksCatchAWrongGradient) {
  // Dropping the value-iteration adjoint (treating Q_1 as r alone) is a plausible bug: the Jet check bites.
  AidaLayout layout = MakeLayout();
  std::mt19937_64 rng(47);
  const auto sequences = RandomSequences(layout, 4, rng);
  const Eigen::VectorXd theta = RandomTheta(layout, rng), u = RandomVector(theta.size(), rng);
  const double jet = DirectionalJet(layout, theta, u, sequences, Weights(1.0));
  AidaLayout wrong = layout;
  wrong.horizon = 1;
  AidaObjective objective(wrong, Weights(1.0));
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(theta.size());
  objective.Evaluate(theta, MakeAidaBatch(sequences, AllIndices(4), layout.num_actions), &gradient);
  EXPECT_GT(std::abs(gradient.dot(u) - jet), 1e-3);
}

TEST_P(AidaGradient, FloatFlowAgreesWithTheDoubleObjective) {
  // Training runs the flow network in float; against the double path (the one checked above), the objective
  // and gradient agree to float's precision. Without a flow the two paths are the same code.
  const AidaLayout layout = MakeLayout();
  std::mt19937_64 rng(59);
  const Eigen::VectorXd theta = RandomTheta(layout, rng);
  const auto sequences = RandomSequences(layout, 6, rng);
  const AidaBatch batch = MakeAidaBatch(sequences, AllIndices(6), layout.num_actions);
  AidaObjective exact(layout, Weights(0.5)), fast(layout, Weights(0.5), Precision::kFloat);
  Eigen::VectorXd g_exact = Eigen::VectorXd::Zero(theta.size()), g_fast = Eigen::VectorXd::Zero(theta.size());
  const double j_exact = exact.Evaluate(theta, batch, &g_exact).objective(Weights(0.5));
  const double j_fast = fast.Evaluate(theta, batch, &g_fast).objective(Weights(0.5));
  const double tolerance = layout.has_flow() ? 1e-5 : 0.0;
  EXPECT_NEAR(j_fast, j_exact, tolerance * std::abs(j_exact));
  EXPECT_LE((g_fast - g_exact).lpNorm<Eigen::Infinity>(), 10 * tolerance * std::max(1.0, g_exact.lpNorm<Eigen::Infinity>()));
  if (layout.has_flow()) {
    EXPECT_GT((g_fast - g_exact).lpNorm<Eigen::Infinity>(), 0.0);  // float really ran
  }
}

INSTANTIATE_TEST_SUITE_P(Layouts, AidaGradient,
                         ::testing::Values(LayoutCase{CovarianceType::kFull, 0}, LayoutCase{CovarianceType::kDiagonal, 0},
                                           LayoutCase{CovarianceType::kTied, 0}, LayoutCase{CovarianceType::kFull, 6},
                                           LayoutCase{CovarianceType::kFull, 0, 3}, LayoutCase{CovarianceType::kDiagonal, 6, 2},
                                           LayoutCase{CovarianceType::kFull, 0, 0, 20}, LayoutCase{CovarianceType::kDiagonal, 6, 2, 10},
                                           LayoutCase{CovarianceType::kTied, 0, 0, 30}),
                         [](const ::testing::TestParamInfo<LayoutCase>& case_info) {
                           return std::string(CovarianceName(case_info.param.covariance)) + (case_info.param.flow_hidden ? "_flow" : "") +
                                  (case_info.param.prediction_steps ? "_prediction" + std::to_string(case_info.param.prediction_steps) : "") +
                                  (case_info.param.num_states != 4 ? "_S" + std::to_string(case_info.param.num_states) : "");
                         });

TEST(MadeMask, MakesTheFlowAutoregressive) {
  // d x_i / d o_j = 0 for j >= i... except the diagonal, checked with Jets on random weights: the Jacobian of
  // the flow is lower triangular and its log-determinant is -sum alpha.
  AidaLayout layout;
  layout.flow_hidden = 7;
  std::mt19937_64 rng(53);
  const Eigen::VectorXd flow = RandomVector(layout.num_flow(), rng).cwiseProduct(MadeMask(layout));
  using Jet = ceres::Jet<double, 3>;
  std::vector<Jet> w(flow.size());
  for (Eigen::Index k = 0; k < flow.size(); ++k) w[k] = Jet(flow[k]);
  VectorX<Jet> o(3), x;
  for (int i = 0; i < 3; ++i) o[i] = Jet(0.3 * i - 0.2, i);
  const Jet log_det = FlowForward<Jet>(layout, w.data(), o, x);
  Eigen::Matrix3d jacobian;
  for (int i = 0; i < 3; ++i) jacobian.row(i) = x[i].v.transpose();
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) EXPECT_EQ(jacobian(i, j), 0.0) << i << "," << j;
  }
  EXPECT_NEAR(std::log(std::abs(jacobian.determinant())), log_det.a, 1e-12);
}

}  // namespace
}  // namespace aida::models
