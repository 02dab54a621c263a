#include "adapt.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

namespace anima::lipsync::adapt {

namespace {
constexpr double kVarianceFloor = 1e-4;  // pocketsphinx's -varfloor
constexpr double kMinOccupancy = 1e-3;  // Gaussians with less of the frames are left out of the M step
}  // namespace

int GaussianParams::dims() const {
  int n = 0;
  for (int d : stream_dims) n += d;
  return n;
}

std::size_t GaussianParams::at(int codebook, int stream, int density) const {
  std::size_t offset = std::size_t(codebook) * std::size_t(densities) * std::size_t(dims());
  for (int s = 0; s < stream; ++s) offset += std::size_t(densities) * std::size_t(stream_dims[std::size_t(s)]);
  return offset + std::size_t(density) * std::size_t(stream_dims[std::size_t(stream)]);
}

Result<GaussianParams> read_gaussian_params(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error("cannot read the acoustic model's Gaussians", {}, path.string());
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_gaussian_params(data, path.string());
}

Result<GaussianParams> parse_gaussian_params(std::string_view data, const std::string& file) {
  if (data.rfind("s3\n", 0) != 0) return make_error("not a Sphinx-3 parameter file (no \"s3\" header)", "byte 0", file);
  const std::size_t end = data.find("endhdr\n");
  if (end == std::string::npos) return make_error("the header has no end (\"endhdr\")", "byte 3", file);
  std::size_t at = end + 7;
  // After the header: a byte-order mark, then int32 counts, then float32 values.
  auto read_u32 = [&](std::uint32_t& v) {
    if (at + 4 > data.size()) return false;
    std::memcpy(&v, data.data() + at, 4);
    at += 4;
    return true;
  };
  std::uint32_t mark = 0;
  if (!read_u32(mark)) return make_error("ends inside the header", "byte " + std::to_string(at), file);
  const bool swap = mark == 0x44332211u;
  if (!swap && mark != 0x11223344u) return make_error("no byte-order mark after the header", "byte " + std::to_string(at - 4), file);
  auto read_int = [&](int& v, const char* what) -> Status {
    std::uint32_t u = 0;
    if (!read_u32(u)) return make_error(std::string("ends before the ") + what, "byte " + std::to_string(at), file);
    if (swap) u = __builtin_bswap32(u);
    if (u > (1u << 24)) return make_error(std::string("implausible ") + what + " " + std::to_string(u), "byte " + std::to_string(at - 4), file);
    v = int(u);
    return ok();
  };
  GaussianParams p;
  ANIMA_CHECK(read_int(p.codebooks, "number of codebooks"));
  ANIMA_CHECK(read_int(p.streams, "number of streams"));
  ANIMA_CHECK(read_int(p.densities, "number of densities"));
  if (p.codebooks < 1 || p.streams < 1 || p.streams > 8 || p.densities < 1) return make_error("empty or implausible dimensions", {}, file);
  p.stream_dims.resize(std::size_t(p.streams));
  for (int& d : p.stream_dims) {
    ANIMA_CHECK(read_int(d, "stream length"));
    if (d < 1 || d > 256) return make_error("implausible stream length " + std::to_string(d), {}, file);
  }
  int count = 0;
  ANIMA_CHECK(read_int(count, "number of values"));
  const std::size_t want = std::size_t(p.codebooks) * std::size_t(p.densities) * std::size_t(p.dims());
  if (std::size_t(count) != want)
    return make_error("holds " + std::to_string(count) + " values where its dimensions say " + std::to_string(want), {}, file);
  if (at + 4 * want > data.size()) return make_error("ends before its " + std::to_string(want) + " values", "byte " + std::to_string(at), file);
  p.values.resize(want);
  for (std::size_t i = 0; i < want; ++i) {
    std::uint32_t u = 0;
    std::memcpy(&u, data.data() + at + 4 * i, 4);
    if (swap) u = __builtin_bswap32(u);
    std::memcpy(&p.values[i], &u, 4);
    if (!std::isfinite(p.values[i])) return make_error("a value is not finite", "value " + std::to_string(i), file);
  }
  return p;
}

Result<Model> read_model(const std::filesystem::path& hmm_dir) {
  Model m;
  ANIMA_TRY(m.means, read_gaussian_params(hmm_dir / "means"));
  ANIMA_TRY(m.variances, read_gaussian_params(hmm_dir / "variances"));
  if (m.means.codebooks != m.variances.codebooks || m.means.densities != m.variances.densities || m.means.stream_dims != m.variances.stream_dims)
    return make_error("the means and variances have different dimensions", {}, hmm_dir.string());
  // The context-independent phones, sorted as pocketsphinx sorts them (byte order).
  std::vector<std::string> names = {"+NSN+", "+SPN+", "SIL"};
  for (int i = 0; i < int(Phone::kSilence); ++i) names.emplace_back(phone_name(Phone(i)));
  std::sort(names.begin(), names.end());
  m.codebook_of_phone.assign(std::size_t(Phone::kSilence) + 1, -1);
  if (m.means.codebooks != int(names.size())) return m;  // another phone set: no adaptation
  for (int i = 0; i <= int(Phone::kSilence); ++i) {
    const auto it = std::find(names.begin(), names.end(), std::string(phone_name(Phone(i))));
    m.codebook_of_phone[std::size_t(i)] = int(it - names.begin());
  }
  return m;
}

std::vector<float> delta_features(std::span<const float> cepstra, int dims) {
  const int frames = dims > 0 ? int(cepstra.size()) / dims : 0;
  std::vector<float> out(std::size_t(frames) * std::size_t(3 * dims));
  auto c = [&](int t, int k) { return cepstra[std::size_t(std::clamp(t, 0, frames - 1)) * std::size_t(dims) + std::size_t(k)]; };
  for (int t = 0; t < frames; ++t) {
    float* f = out.data() + std::size_t(t) * std::size_t(3 * dims);
    for (int k = 0; k < dims; ++k) {
      f[k] = c(t, k);
      f[dims + k] = c(t + 2, k) - c(t - 2, k);
      f[2 * dims + k] = (c(t + 3, k) - c(t - 1, k)) - (c(t + 1, k) - c(t - 3, k));
    }
  }
  return out;
}

Transform Transform::none(std::span<const int> stream_dims) {
  Transform t;
  t.stream_dims.assign(stream_dims.begin(), stream_dims.end());
  for (int n : stream_dims) {
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) t.matrix.push_back(r == c ? 1.0f : 0.0f);
    t.offset.insert(t.offset.end(), std::size_t(n), 0.0f);
  }
  return t;
}

float Transform::at(int stream, int row, int column) const {
  std::size_t first = 0;
  for (int s = 0; s < stream; ++s) first += std::size_t(stream_dims[std::size_t(s)]) * std::size_t(stream_dims[std::size_t(s)]);
  return matrix[first + std::size_t(row) * std::size_t(stream_dims[std::size_t(stream)]) + std::size_t(column)];
}

namespace {

// Solves the symmetric positive definite system a x = b (n x n, row-major) by Cholesky; false
// when it is not positive definite.
bool solve_spd(std::vector<double>& a, std::vector<double>& b, int n) {
  for (int j = 0; j < n; ++j) {
    double d = a[std::size_t(j * n + j)];
    for (int k = 0; k < j; ++k) d -= a[std::size_t(j * n + k)] * a[std::size_t(j * n + k)];
    if (!(d > 0.0)) return false;
    d = std::sqrt(d);
    a[std::size_t(j * n + j)] = d;
    for (int i = j + 1; i < n; ++i) {
      double v = a[std::size_t(i * n + j)];
      for (int k = 0; k < j; ++k) v -= a[std::size_t(i * n + k)] * a[std::size_t(j * n + k)];
      a[std::size_t(i * n + j)] = v / d;
    }
  }
  for (int i = 0; i < n; ++i) {
    double v = b[std::size_t(i)];
    for (int k = 0; k < i; ++k) v -= a[std::size_t(i * n + k)] * b[std::size_t(k)];
    b[std::size_t(i)] = v / a[std::size_t(i * n + i)];
  }
  for (int i = n - 1; i >= 0; --i) {
    double v = b[std::size_t(i)];
    for (int k = i + 1; k < n; ++k) v -= a[std::size_t(k * n + i)] * b[std::size_t(k)];
    b[std::size_t(i)] = v / a[std::size_t(i * n + i)];
  }
  return true;
}

}  // namespace

Transform estimate(const Model& model, std::span<const float> features, std::span<const int> codebook, const EstimateOptions& options) {
  const GaussianParams& mu = model.means;
  const GaussianParams& var = model.variances;
  const int dims = mu.dims();
  Transform t = Transform::none(mu.stream_dims);
  const std::size_t frames = std::min(codebook.size(), dims > 0 ? features.size() / std::size_t(dims) : 0);
  // E: each frame's share of each Gaussian of its codebook, under the model as transformed so
  // far (the frames of a shifted voice would otherwise go to the wrong Gaussians and the
  // estimate fall short of the shift); kept as each Gaussian's occupancy and sum of frames.
  const std::size_t gaussians = std::size_t(mu.codebooks) * std::size_t(mu.streams) * std::size_t(mu.densities);
  std::vector<double> occupancy(gaussians, 0.0), sum(static_cast<std::size_t>(mu.codebooks) * std::size_t(mu.densities) * std::size_t(dims), 0.0);
  std::vector<double> log_like(static_cast<std::size_t>(mu.densities));
  auto gaussian = [&](int cb, int s, int g) { return (std::size_t(cb) * std::size_t(mu.streams) + std::size_t(s)) * std::size_t(mu.densities) + std::size_t(g); };
  // The codebooks the frames use, and per pass their means as transformed so far plus each
  // Gaussian's log normalization (so that a frame costs one distance per Gaussian).
  std::vector<char> in_use(static_cast<std::size_t>(mu.codebooks), 0);
  for (std::size_t f = 0; f < frames; ++f)
    if (codebook[f] >= 0 && codebook[f] < mu.codebooks) in_use[std::size_t(codebook[f])] = 1;
  std::vector<float> moved(mu.values.size()), inverse_var(var.values.size());
  std::vector<double> log_norm(gaussians, 0.0);
  for (std::size_t i = 0; i < var.values.size(); ++i) inverse_var[i] = float(1.0 / std::max(double(var.values[i]), kVarianceFloor));
  for (int cb = 0; cb < mu.codebooks; ++cb)
    for (int s = 0; s < mu.streams; ++s)
      for (int g = 0; g < mu.densities; ++g) {
        const float* iv = inverse_var.data() + var.at(cb, s, g);
        double l = 0.0;
        for (int r = 0; r < mu.stream_dims[std::size_t(s)]; ++r) l += 0.5 * std::log(double(iv[r]));
        log_norm[gaussian(cb, s, g)] = l;
      }
  for (int pass = 0; pass < std::max(options.iterations, 1); ++pass) {
    std::fill(occupancy.begin(), occupancy.end(), 0.0);
    std::fill(sum.begin(), sum.end(), 0.0);
    for (int cb = 0; cb < mu.codebooks; ++cb) {
      if (!in_use[std::size_t(cb)]) continue;
      int first = 0;
      const float* A = t.matrix.data();
      for (int s = 0; s < mu.streams; ++s) {
        const int n = mu.stream_dims[std::size_t(s)];
        for (int g = 0; g < mu.densities; ++g) {
          const float* m = mu.values.data() + mu.at(cb, s, g);
          float* out = moved.data() + mu.at(cb, s, g);
          for (int r = 0; r < n; ++r) {
            float x = t.offset[std::size_t(first + r)];
            for (int c = 0; c < n; ++c) x += A[r * n + c] * m[c];
            out[r] = x;
          }
        }
        A += std::size_t(n) * std::size_t(n);
        first += n;
      }
    }
    double used = 0.0;
    for (std::size_t f = 0; f < frames; ++f) {
      const int cb = codebook[f];
      if (cb < 0 || cb >= mu.codebooks) continue;
      used += 1.0;
      const float* o = features.data() + f * std::size_t(dims);
      int first = 0;  // the stream's first feature dimension
      for (int s = 0; s < mu.streams; ++s) {
        const int n = mu.stream_dims[std::size_t(s)];
        double best = -1e300;
        for (int g = 0; g < mu.densities; ++g) {
          const float* m = moved.data() + mu.at(cb, s, g);
          const float* iv = inverse_var.data() + var.at(cb, s, g);
          float d = 0.0f;
          for (int r = 0; r < n; ++r) {
            const float e = o[first + r] - m[r];
            d += e * e * iv[r];
          }
          const double l = log_norm[gaussian(cb, s, g)] - 0.5 * double(d);
          log_like[std::size_t(g)] = l;
          best = std::max(best, l);
        }
        double total = 0.0;
        for (double& l : log_like) total += (l = std::exp(l - best));
        for (int g = 0; g < mu.densities; ++g) {
          const double post = log_like[std::size_t(g)] / total;
          if (post < 1e-3) continue;
          occupancy[gaussian(cb, s, g)] += post;
          double* x = sum.data() + mu.at(cb, s, g);
          for (int r = 0; r < n; ++r) x[r] += post * double(o[first + r]);
        }
        first += n;
      }
    }
    if (used < 1.0) return t;
    // M: per stream and row r, the weighted least squares of o_r = A_r . mean + b_r (each
    // Gaussian weighted by its occupancy over its variance in r), plus the prior's
    // prior_frames average frames that the model already explains (o = mean).
    const double rho = options.prior_frames / used;
    Transform next = t;
    std::vector<double> G, rhs, xi;
    std::size_t matrix_at = 0;
    int first = 0;
    for (int s = 0; s < mu.streams; ++s) {
      const int n = mu.stream_dims[std::size_t(s)], k = n + 1;  // a row of the matrix and the offset
      for (int r = 0; r < n; ++r) {
        G.assign(std::size_t(k) * std::size_t(k), 0.0);
        rhs.assign(std::size_t(k), 0.0);
        xi.assign(std::size_t(k), 0.0);
        for (int cb = 0; cb < mu.codebooks; ++cb)
          for (int g = 0; g < mu.densities; ++g) {
            const double occ = occupancy[gaussian(cb, s, g)];
            if (occ < kMinOccupancy) continue;
            const float* m = mu.values.data() + mu.at(cb, s, g);
            const double w = 1.0 / std::max(double(var.values[var.at(cb, s, g) + std::size_t(r)]), kVarianceFloor);
            for (int c = 0; c < n; ++c) xi[std::size_t(c)] = m[c];
            xi[std::size_t(k - 1)] = 1.0;
            const double o_sum = sum[mu.at(cb, s, g) + std::size_t(r)];
            const double wo = w * (o_sum + rho * occ * double(m[r])), wg = (1.0 + rho) * w * occ;
            for (int a = 0; a < k; ++a) {
              rhs[std::size_t(a)] += wo * xi[std::size_t(a)];
              const double ga = wg * xi[std::size_t(a)];
              for (int b = a; b < k; ++b) G[std::size_t(a * k + b)] += ga * xi[std::size_t(b)];
            }
          }
        for (int a = 0; a < k; ++a)
          for (int b = 0; b < a; ++b) G[std::size_t(a * k + b)] = G[std::size_t(b * k + a)];
        if (!solve_spd(G, rhs, k)) continue;
        bool finite = true;
        for (double v : rhs) finite &= std::isfinite(v);
        if (!finite) continue;
        float* row = next.matrix.data() + matrix_at + std::size_t(r * n);
        for (int c = 0; c < n; ++c) row[c] = float(rhs[std::size_t(c)]);
        next.offset[std::size_t(first + r)] = float(rhs[std::size_t(k - 1)]);
      }
      matrix_at += std::size_t(n) * std::size_t(n);
      first += n;
    }
    t = std::move(next);
  }
  return t;
}

std::string mllr_text(const Transform& t) {
  std::string out = "1\n" + std::to_string(t.stream_dims.size()) + "\n";
  char number[32];
  int first = 0;
  for (int s = 0; s < int(t.stream_dims.size()); ++s) {
    const int n = t.stream_dims[std::size_t(s)];
    out += std::to_string(n) + "\n";
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) {
        std::snprintf(number, sizeof number, "%.7g ", double(t.at(s, r, c)));
        out += number;
      }
      out += "\n";
    }
    for (int r = 0; r < n; ++r) {
      std::snprintf(number, sizeof number, "%.7g ", double(t.offset[std::size_t(first + r)]));
      out += number;
    }
    out += "\n";
    for (int r = 0; r < n; ++r) out += "1 ";  // the variances unchanged
    out += "\n";
    first += n;
  }
  return out;
}

}  // namespace anima::lipsync::adapt
