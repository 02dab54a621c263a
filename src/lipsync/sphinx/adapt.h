#pragma once
// Adapting pocketsphinx's acoustic model to one utterance (inside lipsync_sphinx, not public).
// The speech the aligner hears is often unlike the model's training speakers (a synthetic voice,
// an accent, a microphone): a diagonal MLLR transform moves the model's Gaussian means towards
// it, each feature dimension scaled and shifted (mean' = scale * mean + offset), estimated from a
// first alignment of the same utterance. Diagonal, because one utterance of a few seconds holds
// too few frames for a full 39 x 39 matrix; shrunk towards no change by a prior worth
// `prior_frames` frames, so that a short utterance moves the model little.
//
// The model is the en-us one Debian ships: phonetically tied mixtures, one codebook of Gaussians
// per context-independent phone, three streams (cepstra, deltas, double deltas).
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/result.h"
#include "anima/lipsync/phones.h"

namespace anima::lipsync::adapt {

// A Sphinx-3 parameter file ("s3" header, then n codebooks x streams x densities of per-stream
// vectors): the model's Gaussian means or variances.
struct GaussianParams {
  int codebooks = 0, streams = 0, densities = 0;
  std::vector<int> stream_dims;  // dimensions per stream
  std::vector<float> values;     // [codebook][stream][density][dim], streams one after another
  int dims() const;              // sum of stream_dims
  // Offset of (codebook, stream, density)'s first value.
  std::size_t at(int codebook, int stream, int density) const;
};

Result<GaussianParams> read_gaussian_params(const std::filesystem::path& path);
// The same from the file's bytes (`file` names it in errors).
Result<GaussianParams> parse_gaussian_params(std::string_view data, const std::string& file);

// The model's codebooks: means, variances, and which codebook a phone uses.
struct Model {
  GaussianParams means, variances;
  // The codebook of each phone (Phone order, silence last), -1 where the model has none. The
  // codebooks are the model's context-independent phones in sorted order (+NSN+, +SPN+, AA, ..
  // ZH, with SIL among them): a model with another number of codebooks is not adapted.
  std::vector<int> codebook_of_phone;
};

Result<Model> read_model(const std::filesystem::path& hmm_dir);

// Sphinx's 1s_c_d_dd features from `frames` cepstra of `dims` coefficients (mean already
// removed): per frame the cepstrum, its delta c[t+2] - c[t-2] and double delta
// (c[t+3] - c[t-1]) - (c[t+1] - c[t-3]), frames past the ends repeating the end ones.
std::vector<float> delta_features(std::span<const float> cepstra, int dims);

// New means per stream: mean' = matrix * mean + offset (the variances stay: scaling them too, one
// factor per dimension, gave 0.865 rather than 0.866 frame accuracy on the corpus).
struct Transform {
  std::vector<int> stream_dims;
  std::vector<float> matrix;  // per stream its n x n matrix, row-major, streams one after another
  std::vector<float> offset;  // per feature dimension
  static Transform none(std::span<const int> stream_dims);
  float at(int stream, int row, int column) const;
  bool operator==(const Transform&) const = default;
};

struct EstimateOptions {
  double prior_frames = 200;  // how many frames' worth of "no change" the estimate starts from
  int iterations = 3;         // rounds of EM
};

// The transform that best explains `features` (frames x model dims) with each frame's codebook
// (`codebook[t]`, -1: frame not used), the Gaussians of a codebook weighted by their posterior
// (mixture weights taken as equal).
Transform estimate(const Model& model, std::span<const float> features, std::span<const int> codebook, const EstimateOptions& options = {});

// The transform in the text format pocketsphinx's ps_mllr_read() reads (one class).
std::string mllr_text(const Transform& t);

}  // namespace anima::lipsync::adapt
