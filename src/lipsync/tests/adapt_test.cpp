// Speaker adaptation's parts: the model's parameter files read back, Sphinx's delta features, and
// the diagonal transform estimated from frames made with a known one.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "../sphinx/adapt.h"

namespace {

using namespace anima;
using namespace anima::lipsync;

// A Sphinx-3 parameter file: header, byte-order mark, counts, values.
std::string s3_file(int codebooks, std::vector<int> dims, int densities, const std::vector<float>& values, int count = -1) {
  std::string out = "s3\nversion 1.0\nchksum0 no\nendhdr\n";
  auto put = [&](std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  put(0x11223344u);
  put(std::uint32_t(codebooks));
  put(std::uint32_t(dims.size()));
  put(std::uint32_t(densities));
  for (int d : dims) put(std::uint32_t(d));
  put(std::uint32_t(count >= 0 ? count : int(values.size())));
  for (float f : values) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    put(u);
  }
  return out;
}

std::filesystem::path write_temp(const std::string& name, const std::string& data) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path, std::ios::binary) << data;
  return path;
}

TEST(Adapt, ParameterFilesReadBackAndBadOnesFailClearly) {
  // 2 codebooks x 2 streams (3 and 1 dims) x 2 densities = 16 values.
  std::vector<float> values(16);
  for (int i = 0; i < 16; ++i) values[std::size_t(i)] = 0.5f * float(i);
  const auto good = write_temp("anima_adapt_good", s3_file(2, {3, 1}, 2, values));
  auto p = adapt::read_gaussian_params(good);
  ASSERT_TRUE(p.has_value()) << p.error().message();
  EXPECT_EQ(p->codebooks, 2);
  EXPECT_EQ(p->densities, 2);
  EXPECT_EQ(p->dims(), 4);
  // Codebook 1, stream 1 (one dim), density 1: after 8 values of codebook 0, 2 x 3 of stream 0.
  EXPECT_EQ(p->at(1, 1, 1), 8u + 6u + 1u);
  EXPECT_FLOAT_EQ(p->values[p->at(1, 1, 1)], 0.5f * 15.0f);
  EXPECT_FLOAT_EQ(p->values[p->at(0, 0, 1) + 2], 0.5f * 5.0f);

  const auto wrong_count = write_temp("anima_adapt_count", s3_file(2, {3, 1}, 2, values, 15));
  auto bad = adapt::read_gaussian_params(wrong_count);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().what.find("16"), std::string::npos) << bad.error().message();
  EXPECT_EQ(bad.error().file, wrong_count.string());

  std::string cut = s3_file(2, {3, 1}, 2, values);
  cut.resize(cut.size() - 6);
  EXPECT_FALSE(adapt::read_gaussian_params(write_temp("anima_adapt_cut", cut)).has_value());
  EXPECT_FALSE(adapt::read_gaussian_params(write_temp("anima_adapt_text", "not a model\n")).has_value());
  std::string nan = s3_file(2, {3, 1}, 2, values);
  const float q = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + nan.size() - 4, &q, 4);
  EXPECT_FALSE(adapt::read_gaussian_params(write_temp("anima_adapt_nan", nan)).has_value());
  EXPECT_FALSE(adapt::read_gaussian_params("/nonexistent/means").has_value());
  for (const char* n : {"anima_adapt_good", "anima_adapt_count", "anima_adapt_cut", "anima_adapt_text", "anima_adapt_nan"})
    std::filesystem::remove(std::filesystem::temp_directory_path() / n);
}

// Damaged files (bytes changed, cut short, grown) give an error or dimensions that agree with
// the values read, never a crash (run under the sanitizers in CI).
TEST(Adapt, DamagedParameterFilesNeverCrash) {
  const std::string good = s3_file(2, {4, 5, 3}, 5, std::vector<float>(2 * 12 * 5, 1.0f));
  ASSERT_TRUE(adapt::parse_gaussian_params(good, "good").has_value());
  std::mt19937 rng(3);
  int errors = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string d = good;
    switch (trial % 3) {
      case 0:
        for (int k = 0; k < 1 + int(rng() % 4); ++k) d[rng() % d.size()] = char(rng());
        break;
      case 1: d.resize(rng() % d.size()); break;
      default: d.insert(rng() % d.size(), std::string(1 + rng() % 8, char(rng())));
    }
    const auto p = adapt::parse_gaussian_params(d, "damaged");
    if (!p) {
      ++errors;
      EXPECT_EQ(p.error().file, "damaged");
      continue;
    }
    EXPECT_EQ(p->values.size(), std::size_t(p->codebooks) * std::size_t(p->densities) * std::size_t(p->dims()));
  }
  EXPECT_GT(errors, 1000);  // most damage is caught
}

TEST(Adapt, DeltaFeaturesFollowSphinx) {
  // A ramp c[t] = t (one coefficient) and a parabola c[t] = t^2 (another), 10 frames.
  std::vector<float> cep;
  for (int t = 0; t < 10; ++t) {
    cep.push_back(float(t));
    cep.push_back(float(t * t));
  }
  const std::vector<float> f = adapt::delta_features(cep, 2);
  ASSERT_EQ(f.size(), 10u * 6u);
  const int t = 5;
  const float* x = f.data() + t * 6;
  EXPECT_FLOAT_EQ(x[0], 5.0f);
  EXPECT_FLOAT_EQ(x[2], 4.0f);              // (t + 2) - (t - 2)
  EXPECT_FLOAT_EQ(x[3], 4.0f * 2.0f * t);   // (t+2)^2 - (t-2)^2 = 8t
  EXPECT_FLOAT_EQ(x[4], 0.0f);              // a ramp has no double delta
  EXPECT_FLOAT_EQ(x[5], 16.0f);             // ((t+3)^2 - (t-1)^2) - ((t+1)^2 - (t-3)^2) = (8t + 8) - (8t - 8)
  // At the first frame the frames before repeat frame 0: delta c[2] - c[0].
  EXPECT_FLOAT_EQ(f[2], 2.0f);
}

// A model of one codebook, one stream of 2 dims: `densities` Gaussians with means spread over
// -10..10 and the given variances in either dimension.
adapt::Model two_dim_model(int densities, float variance0, float variance1, std::mt19937& rng) {
  adapt::Model m;
  for (adapt::GaussianParams* p : {&m.means, &m.variances}) {
    p->codebooks = 1;
    p->streams = 1;
    p->densities = densities;
    p->stream_dims = {2};
  }
  std::uniform_real_distribution<float> spread(-10.0f, 10.0f);
  for (int g = 0; g < densities; ++g) {
    m.means.values.push_back(spread(rng));
    m.means.values.push_back(spread(rng));
    m.variances.values.push_back(variance0);
    m.variances.values.push_back(variance1);
  }
  return m;
}

// Frames drawn from 8 Gaussians after a known transform of the means: the estimate finds the
// transform, and a strong prior keeps it near none.
TEST(Adapt, EstimateRecoversAKnownTransform) {
  std::mt19937 rng(7);
  const adapt::Model m = two_dim_model(8, 0.2f, 0.3f, rng);
  const float scale[2] = {1.15f, 0.9f}, offset[2] = {0.8f, -0.6f};
  std::normal_distribution<float> noise(0.0f, 0.3f);
  std::vector<float> features;
  std::vector<int> codebook;
  for (int i = 0; i < 2000; ++i) {
    const int g = i % 8;
    for (int k = 0; k < 2; ++k) features.push_back(scale[k] * m.means.values[std::size_t(2 * g + k)] + offset[k] + 0.2f * noise(rng));
    codebook.push_back(i % 5 == 4 ? -1 : 0);  // some frames not used
  }
  adapt::EstimateOptions no_prior;
  no_prior.prior_frames = 0.0;
  const adapt::Transform t = adapt::estimate(m, features, codebook, no_prior);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(t.at(0, k, k), scale[k], 0.03) << k;
    EXPECT_NEAR(t.at(0, k, 1 - k), 0.0f, 0.03) << k;  // the dimensions stay apart
    EXPECT_NEAR(t.offset[std::size_t(k)], offset[k], 0.2) << k;
  }
  adapt::EstimateOptions strong_prior;
  strong_prior.prior_frames = 1e6;
  const adapt::Transform held = adapt::estimate(m, features, codebook, strong_prior);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(held.at(0, k, k), 1.0f, 0.01) << k;
    EXPECT_NEAR(held.offset[std::size_t(k)], 0.0f, 0.05) << k;
  }
  EXPECT_NE(t, adapt::Transform::none(m.means.stream_dims));
  // Text for pocketsphinx: one class, one stream of 2, the matrix, offsets and unit variance scales.
  EXPECT_EQ(adapt::mllr_text(adapt::Transform::none(m.means.stream_dims)), "1\n1\n2\n1 0 \n0 1 \n0 0 \n1 1 \n");
  std::vector<int> none(codebook.size(), -1);
  EXPECT_EQ(adapt::estimate(m, features, none), adapt::Transform::none(m.means.stream_dims));
}

// A small rotation mixed into the scales is found too.
TEST(Adapt, FullEstimateRecoversAMatrix) {
  std::mt19937 rng(11);
  const adapt::Model m = two_dim_model(16, 0.2f, 0.2f, rng);
  const float A[2][2] = {{1.05f, 0.15f}, {-0.1f, 0.95f}}, b[2] = {0.5f, -0.4f};
  std::normal_distribution<float> noise(0.0f, 0.3f);
  std::vector<float> features;
  std::vector<int> codebook;
  for (int i = 0; i < 3200; ++i) {
    const float* mean = m.means.values.data() + 2 * (i % 16);
    for (int r = 0; r < 2; ++r) features.push_back(A[r][0] * mean[0] + A[r][1] * mean[1] + b[r] + noise(rng));
    codebook.push_back(0);
  }
  adapt::EstimateOptions no_prior;
  no_prior.prior_frames = 0.0;
  const adapt::Transform t = adapt::estimate(m, features, codebook, no_prior);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) EXPECT_NEAR(t.at(0, r, c), A[r][c], 0.02) << r << "," << c;
    EXPECT_NEAR(t.offset[std::size_t(r)], b[r], 0.1) << r;
  }
}

TEST(Adapt, DebiansModelHasACodebookPerPhone) {
  const std::filesystem::path hmm = "/usr/share/pocketsphinx/model/en-us/en-us";
  if (!std::filesystem::exists(hmm / "means")) GTEST_SKIP() << "no pocketsphinx-en-us model at " << hmm;
  auto m = adapt::read_model(hmm);
  ASSERT_TRUE(m.has_value()) << m.error().message();
  EXPECT_EQ(m->means.codebooks, 42);
  EXPECT_EQ(m->means.stream_dims, (std::vector<int>{13, 13, 13}));
  // +NSN+ +SPN+ AA AE ...: AA is codebook 2, SIL 32 (after SH), ZH the last.
  EXPECT_EQ(m->codebook_of_phone[std::size_t(Phone::kAA)], 2);
  EXPECT_EQ(m->codebook_of_phone[std::size_t(Phone::kSilence)], 32);
  EXPECT_EQ(m->codebook_of_phone[std::size_t(Phone::kZH)], 41);
  int positive = 0;
  for (float v : m->variances.values) {
    ASSERT_GE(v, 0.0f);
    positive += v > 0.0f;
  }
  EXPECT_GT(positive, int(m->variances.values.size()) * 9 / 10);
}

}  // namespace
