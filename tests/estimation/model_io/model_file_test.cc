#include "model_io/model_file.h"
#include "model_io/agent_factory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "models/mlp.h"
#include "test_util/synthetic_road.h"

namespace aida::model_io {
namespace {

using ::testing::HasSubstr;

Discretisation SmallDiscretisation() {
  Discretisation d;
  d.mixture.weights = (Eigen::VectorXd(3) << 0.2, 0.5, 0.3).finished();
  d.mixture.means = (Eigen::VectorXd(3) << -1.0, 0.0, 0.7).finished();
  d.mixture.variances = (Eigen::VectorXd(3) << 0.1, 0.01, 0.05).finished();
  d.normalisation.mean << 20.0, 0.1, 0.0, 8.0;
  d.normalisation.sd << 10.0, 1.5, 0.1, 4.0;
  d.id = DiscretisationId(d);
  return d;
}

ModelFile SmallMlpModel() {
  ModelFile m;
  m.model_type = "bc-mlp";
  m.hyperparameters = {{"hidden", {4, 4}}};
  m.discretisation = SmallDiscretisation();
  m.seed = 3;
  m.data_hash = "0123456789abcdef";
  m.code_version = "test";
  m.parameters = models::InitialiseMlp(models::MlpLayout({3, 4, 4, 3}), 5);
  m.parameters[2] = 1.0 / 3.0;  // a value that needs all 17 digits
  m.training = {{"train_loss", {1.0, 0.5}}};
  return m;
}

TEST(ModelFile, RoundTripIsExact) {
  testing::TempDir dir;
  const ModelFile m = SmallMlpModel();
  WriteModelFile(dir / "m.json", m);
  const ModelFile back = ReadModelFile(dir / "m.json");
  EXPECT_EQ(back.model_type, m.model_type);
  EXPECT_EQ(back.parameters, m.parameters);
  EXPECT_EQ(back.discretisation.id, m.discretisation.id);
  EXPECT_EQ(back.discretisation.mixture.variances, m.discretisation.mixture.variances);
  EXPECT_EQ(back.seed, 3u);
  EXPECT_EQ(back.training, m.training);
}

class CorruptModel : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteModelFile(path_, SmallMlpModel());
    json_ = nlohmann::json::parse(ReadWholeFile(path_));
  }
  void ExpectRejected(const nlohmann::json& j, const std::string& text) {
    std::ofstream(path_, std::ios::trunc) << j.dump();
    try {
      ReadModelFile(path_);
      FAIL() << text;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(text));
      EXPECT_THAT(e.what(), HasSubstr(path_.string()));
    }
  }
  testing::TempDir dir_;
  std::filesystem::path path_ = dir_ / "m.json";
  nlohmann::json json_;
};

TEST_F(CorruptModel, UnknownVersion) {
  json_["format_version"] = 7;
  ExpectRejected(json_, "unsupported model format version 7");
}

TEST_F(CorruptModel, WrongShape) {
  json_["parameters"].erase(json_["parameters"].begin());
  ExpectRejected(json_, "hyperparameters need");
}

TEST_F(CorruptModel, NanOrInfiniteWeight) {
  // JSON has no NaN; a writer that emits it (as Python's json does) or an overflowing literal must be refused.
  for (const std::string bad : {"NaN", "1e400"}) {
    std::string text = json_.dump();
    const auto pos = text.find("\"parameters\":[") + 14;
    text.replace(pos, text.find(',', pos) - pos, bad);
    std::ofstream(path_, std::ios::trunc) << text;
    EXPECT_THROW(ReadModelFile(path_), InputError) << bad;
  }
}

TEST_F(CorruptModel, TamperedDiscretisation) {
  json_["discretisation"]["means_mps2"][0] = -1.1;
  ExpectRejected(json_, "id does not match its contents");
}

TEST_F(CorruptModel, UnknownModelType) {
  json_["model_type"] = "transformer";
  ExpectRejected(json_, "unknown model type 'transformer'");
}

TEST_F(CorruptModel, OtherFeatures) {
  json_["feature_names"] = {"speed_mps"};
  ExpectRejected(json_, "other features");
}

// The label rule is part of the discretisation: written, read back, in the id (so a model trained on one
// rule's labels refuses the other's discretisation); a file without it (written before it existed) reads as
// most_probable with its id unchanged.
TEST(ModelFile, TheLabelRuleIsStoredAndPartOfTheId) {
  testing::TempDir dir;
  ModelFile m = SmallMlpModel();
  const std::string most_probable_id = m.discretisation.id;
  m.discretisation.label_rule = models::ActionLabelRule::kNearestMean;
  m.discretisation.id = DiscretisationId(m.discretisation);
  EXPECT_NE(m.discretisation.id, most_probable_id);
  EXPECT_EQ(m.discretisation.Label(0.5), 2);  // nearest mean 0.7
  WriteModelFile(dir / "m.json", m);
  const ModelFile back = ReadModelFile(dir / "m.json");
  EXPECT_EQ(back.discretisation.label_rule, models::ActionLabelRule::kNearestMean);
  EXPECT_EQ(back.discretisation.id, m.discretisation.id);
  EXPECT_THROW(RequireDiscretisation(back, SmallDiscretisation(), "m.json"), InputError);

  nlohmann::json j = DiscretisationToJson(SmallDiscretisation());
  EXPECT_EQ(j["label_rule"], "most_probable");
  j.erase("label_rule");
  const Discretisation old = DiscretisationFromJson(j, "old.json");
  EXPECT_EQ(old.label_rule, models::ActionLabelRule::kMostProbable);
  EXPECT_EQ(old.id, most_probable_id);
  j["label_rule"] = "nearest_mean";  // the rule changed without its id
  EXPECT_THROW(DiscretisationFromJson(j, "edited.json"), InputError);
  j["label_rule"] = "midpoint";
  try {
    DiscretisationFromJson(j, "bad.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("label_rule"));
  }
}

// The training support is written, read back and part of the id; a file without it (written before it
// existed) reads as unknown with its id unchanged; a support edited without its id, or one whose bounds
// make no sense, is refused naming the field.
TEST(ModelFile, TheTrainingSupportIsStoredAndPartOfTheId) {
  Discretisation d = SmallDiscretisation();
  const std::string without_id = d.id;
  d.support.quantile = 0.001;
  d.support.low << 2.0, -9.0, -0.5, 0.8;
  d.support.high << 59.0, 8.0, 0.6, 23.0;
  d.id = DiscretisationId(d);
  EXPECT_NE(d.id, without_id);
  nlohmann::json j = DiscretisationToJson(d);
  const Discretisation back = DiscretisationFromJson(j, "d.json");
  ASSERT_TRUE(back.support.known());
  EXPECT_EQ(back.support.low, d.support.low);
  EXPECT_EQ(back.support.high, d.support.high);
  EXPECT_EQ(back.id, d.id);

  nlohmann::json old = DiscretisationToJson(SmallDiscretisation());
  EXPECT_FALSE(old.contains("support"));
  EXPECT_FALSE(DiscretisationFromJson(old, "old.json").support.known());

  j["support"]["low"][3] = 0.0;  // widened without a new id
  EXPECT_THROW(DiscretisationFromJson(j, "edited.json"), InputError);
  j["support"]["low"][3] = 30.0;  // above its high
  try {
    DiscretisationFromJson(j, "bad.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.json"));
    EXPECT_THAT(e.what(), HasSubstr("support"));
  }
  j["support"]["low"] = {1.0, 2.0};
  EXPECT_THROW(DiscretisationFromJson(j, "short.json"), InputError);
}

TEST(ModelFile, RefusesAnotherDiscretisation) {
  const ModelFile m = SmallMlpModel();
  Discretisation other = SmallDiscretisation();
  other.mixture.means[0] = -1.2;
  other.id = DiscretisationId(other);
  EXPECT_THROW(RequireDiscretisation(m, other, "m.json"), InputError);
  EXPECT_NO_THROW(RequireDiscretisation(m, SmallDiscretisation(), "m.json"));
}

TEST(MakeAgent, LoadedMlpModelDrivesLikeItsForwardPass) {
  testing::TempDir dir;
  WriteModelFile(dir / "m.json", SmallMlpModel());
  const ModelFile m = ReadModelFile(dir / "m.json");
  auto agent = MakeAgent(m, "m.json");
  const features::CarFollowingObservation o{18.0, -0.4, -0.02, 7.0};
  agent->Observe(o);
  models::MatrixX<double> x(1, 3), logits;
  x << (18.0 - 20.0) / 10.0, (-0.4 - 0.1) / 1.5, (-0.02 - 0.0) / 0.1;
  models::MlpForward<double>(models::MlpLayout({3, 4, 4, 3}), m.parameters.data(), x, logits);
  const Eigen::RowVectorXd e = (logits.array() - logits.maxCoeff()).exp();
  EXPECT_LT((agent->ActionProbabilities().transpose() - e / e.sum()).cwiseAbs().maxCoeff(), 1e-12);
  std::mt19937_64 rng(1);
  const double a = agent->SampleAcceleration(rng);
  EXPECT_TRUE(a == -1.0 || a == 0.0 || a == 0.7);  // a component mean
}

TEST(MakeAgent, IdmModelUsesItsParameters) {
  ModelFile m = SmallMlpModel();
  m.model_type = "idm";
  m.parameters.resize(6);
  m.parameters << 14, 1.1, 2.0, 1.2, 1.8, 0.4;
  auto agent = MakeAgent(m, "idm.json");
  agent->Observe({20.0, -1.0, -0.05, 10.0});
  std::mt19937_64 rng(1);
  EXPECT_DOUBLE_EQ(agent->SampleAcceleration(rng), models::IdmAcceleration({14, 1.1, 2.0, 1.2, 1.8}, 10.0, 20.0, -1.0));
}

}  // namespace
}  // namespace aida::model_io

namespace aida::model_io {
namespace {

ModelFile SmallAidaModel(const std::string& covariance, int flow_hidden) {
  ModelFile m = SmallMlpModel();
  m.model_type = "aida";
  m.hyperparameters = {{"num_states", 4}, {"horizon", 6}, {"covariance", covariance}, {"flow_hidden", flow_hidden}, {"lambda", 1.0}};
  const models::AidaLayout layout = AidaLayoutOf(m.hyperparameters, 3, "test");
  m.parameters = Eigen::VectorXd::LinSpaced(layout.num_parameters(), -0.5, 0.5);
  return m;
}

TEST(AidaModelFile, RoundTripIsExactAndTheAgentStartsFromThePrior) {
  testing::TempDir dir;
  for (const auto& [covariance, flow] : std::vector<std::pair<std::string, int>>{{"full", 0}, {"diagonal", 0}, {"tied", 5}}) {
    const ModelFile m = SmallAidaModel(covariance, flow);
    WriteModelFile(dir.path() / "aida.json", m);
    const ModelFile r = ReadModelFile(dir.path() / "aida.json");
    EXPECT_EQ(r.parameters, m.parameters) << covariance;
    auto agent = MakeAgent(r, "aida.json");
    agent->Observe({15.0, 0.2, 0.01, 7.0});
    EXPECT_EQ(agent->Belief().size(), 4);
    EXPECT_EQ(agent->ActionProbabilities().size(), 3);
    EXPECT_NEAR(agent->ActionProbabilities().sum(), 1.0, 1e-12);
  }
}

TEST(AidaModelFile, WrongShapeAndUnknownCovarianceAreRejected) {
  testing::TempDir dir;
  ModelFile m = SmallAidaModel("full", 0);
  m.hyperparameters["num_states"] = 5;  // parameters are for 4 states
  WriteModelFile(dir.path() / "a.json", m);
  try {
    ReadModelFile(dir.path() / "a.json");
    FAIL() << "accepted a wrong shape";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("parameters"));
  }
  m = SmallAidaModel("full", 0);
  m.hyperparameters["covariance"] = "spherical";
  WriteModelFile(dir.path() / "b.json", m);
  try {
    ReadModelFile(dir.path() / "b.json");
    FAIL() << "accepted an unknown covariance";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("spherical"));
  }
}

}  // namespace
}  // namespace aida::model_io

namespace aida::model_io {
namespace {

// Parameter counts of the four layouts, written out from the architectures (the report's protocol table
// puts these beside the paper's 6 / 4,125 / 6,465 / 7,670).
TEST(ParameterCount, EqualsEachArchitecturesClosedForm) {
  const int K = 15, D = 3;
  EXPECT_EQ(ExpectedParameterCount("idm", {}, K, "test"), 6);
  // BC-MLP 3 -> 40 -> 40 -> 40 -> K: weights and biases per layer.
  EXPECT_EQ(ExpectedParameterCount("bc-mlp", {{"hidden", {40, 40, 40}}}, K, "test"), (3 * 40 + 40) + 2 * (40 * 40 + 40) + (40 * K + K));
  // BC-RNN: GRU 3 -> 30 (three gates, input and hidden weights, two biases each, learned h0) + MLP 30 -> 30 x 3 -> K.
  EXPECT_EQ(ExpectedParameterCount("bc-rnn", {{"gru_hidden", 30}, {"head_hidden", {30, 30, 30}}}, K, "test"),
            3 * (3 * 30 + 30 * 30 + 2 * 30) + 30 + 3 * (30 * 30 + 30) + (30 * K + K));
  // AIDA S = 20: transitions A S^2, preferences and prior 2 S, means S D, full Cholesky S D (D + 1) / 2, and
  // the MADE flow 3 -> 30 -> 30 -> 6.
  const int S = 20;
  const long flow = (D * 30 + 30) + (30 * 30 + 30) + (30 * 2 * D + 2 * D);
  const nlohmann::json aida = {{"num_states", S}, {"horizon", 30}, {"covariance", "full"}, {"flow_hidden", 30}};
  EXPECT_EQ(ExpectedParameterCount("aida", aida, K, "test"), K * S * S + 2 * S + S * D + S * D * (D + 1) / 2 + flow);
  nlohmann::json gauss = aida;
  gauss["flow_hidden"] = 0;
  gauss["covariance"] = "diagonal";
  EXPECT_EQ(ExpectedParameterCount("aida", gauss, K, "test"), K * S * S + 2 * S + S * D + S * D);
}

}  // namespace
}  // namespace aida::model_io
