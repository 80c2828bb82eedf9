#include "piv/fft_correlator.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <new>

#include "core/error.hpp"

namespace gd::piv {

namespace {

// The one lock around FFTW's planner (plan creation and destruction are not thread-safe).
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}

template <class T>
T* fftw_alloc(std::size_t n) {
  void* p = fftwf_malloc(n * sizeof(T));
  if (!p) throw std::bad_alloc();
  return static_cast<T*>(p);
}

// Strides padded to 64 bytes, so every block handed to FFTW has the alignment of the planning
// arrays (a requirement of the new-array execute functions).
int real_stride(int p) {
  return (p + 15) / 16 * 16;
}
int complex_stride(int p) {
  return (p + 7) / 8 * 8;
}

}  // namespace

int fft_friendly_size(int at_least) {
  for (int n = std::max(1, at_least);; ++n) {
    int m = n;
    for (int f : {2, 3, 5})
      while (m % f == 0) m /= f;
    if (m == 1) return n;
  }
}

// Layout. The 2-D transforms run as 1-D passes so that the zero padding is not transformed,
// and real lines are transformed two at a time as one complex line (z = x1 + i·x2, then
// X1 = (Z(k) + conj Z(−k))/2, X2 = (Z(k) − conj Z(−k))/2i) — with FFTW_ESTIMATE plans this
// is about twice as fast as FFTW's own r2c/c2r on these sizes.
//   forward:  pairs of window rows -> complex row FFTs -> split, written transposed into the
//             spectrum (line kx = 0..p/2 holds p values over ky) -> complex line FFTs
//   inverse:  complex line FFTs -> for each pair of needed lag rows, the Hermitian row
//             spectra packed into one complex line -> complex FFT -> real and imaginary parts
struct FftCorrelator::Workspace::Buffers {
  int n, p, sr, sc, pairs;
  fftwf_complex* za = nullptr;  // window A, rows packed in pairs: `pairs` lines of sc
  fftwf_complex* zb = nullptr;  // window B
  fftwf_complex* fa = nullptr;  // spectra, transposed: p/2 + 1 lines of sc
  fftwf_complex* fb = nullptr;
  fftwf_complex* zi = nullptr;  // inverse row pairs: up to p/2 + 1 lines of sc
  float* plane = nullptr;       // correlation: p rows of sr (only rows of needed lags set)
  Buffers(int window, int padded)
      : n(window),
        p(padded),
        sr(real_stride(padded)),
        sc(complex_stride(padded)),
        pairs((window + 1) / 2) {
    const std::size_t zsize = static_cast<std::size_t>(pairs) * sc;
    const std::size_t fsize = static_cast<std::size_t>(p / 2 + 1) * sc;
    const std::size_t isize = static_cast<std::size_t>(p / 2 + 1) * sc;
    const std::size_t psize = static_cast<std::size_t>(p) * sr;
    try {
      za = fftw_alloc<fftwf_complex>(zsize);
      zb = fftw_alloc<fftwf_complex>(zsize);
      fa = fftw_alloc<fftwf_complex>(fsize);
      fb = fftw_alloc<fftwf_complex>(fsize);
      zi = fftw_alloc<fftwf_complex>(isize);
      plane = fftw_alloc<float>(psize);
    } catch (...) {
      release();
      throw;
    }
    std::memset(za, 0, zsize * sizeof(fftwf_complex));
    std::memset(zb, 0, zsize * sizeof(fftwf_complex));
    std::memset(fa, 0, fsize * sizeof(fftwf_complex));
    std::memset(fb, 0, fsize * sizeof(fftwf_complex));
    std::memset(zi, 0, isize * sizeof(fftwf_complex));
    std::memset(plane, 0, psize * sizeof(float));
  }
  ~Buffers() { release(); }
  Buffers(const Buffers&) = delete;
  Buffers& operator=(const Buffers&) = delete;
  void release() {
    for (fftwf_complex* q : {za, zb, fa, fb, zi}) fftwf_free(q);
    fftwf_free(plane);
    za = zb = fa = fb = zi = nullptr;
    plane = nullptr;
  }
};

FftCorrelator::Workspace::Workspace(int window, int padded)
    : b_(std::make_unique<Buffers>(window, padded)) {}
FftCorrelator::Workspace::Workspace(Workspace&&) noexcept = default;
FftCorrelator::Workspace& FftCorrelator::Workspace::operator=(Workspace&&) noexcept = default;
FftCorrelator::Workspace::~Workspace() = default;

struct FftCorrelator::Plans {
  fftwf_plan rows_forward = nullptr;  // `pairs` complex lines, in place
  fftwf_plan cols_forward = nullptr;  // p/2 + 1 complex lines, in place
  fftwf_plan cols_inverse = nullptr;
  fftwf_plan rows_inverse = nullptr;  // up to p/2 + 1 complex lines, in place
  std::vector<int> lag_rows;          // rows of the plane the peak search reads
};

FftCorrelator::FftCorrelator(int window, CorrelationMode mode)
    : n_(window), p_(0), mode_(mode), plans_(std::make_unique<Plans>()) {
  if (window < 8) throw Error("correlation", "window must be at least 8 px");
  p_ = mode == CorrelationMode::Linear ? fft_friendly_size((3 * window + 1) / 2) : window;
  auto& P = *plans_;
  // Lags sy in [−(n/2 − 1), n/2]: the peak search, its ±1 neighbours and the SNR region.
  for (int sy = -(n_ / 2 - 1); sy <= n_ / 2; ++sy) {
    const int row = sy < 0 ? sy + p_ : sy;
    if (std::find(P.lag_rows.begin(), P.lag_rows.end(), row) == P.lag_rows.end())
      P.lag_rows.push_back(row);
  }
  std::sort(P.lag_rows.begin(), P.lag_rows.end());
  Workspace::Buffers probe(n_, p_);
  const int sc = probe.sc, half = p_ / 2 + 1, p = p_;
  const int inv_lines = static_cast<int>(P.lag_rows.size() + 1) / 2;
  // FFTW_ESTIMATE: the plans do not depend on timings, so every run (whatever its thread
  // count) executes the same arithmetic and gives bit-identical vectors.
  const unsigned flags = FFTW_ESTIMATE;
  std::lock_guard lock(planner_mutex());
  P.rows_forward = fftwf_plan_many_dft(1, &p, probe.pairs, probe.za, nullptr, 1, sc, probe.za,
                                       nullptr, 1, sc, FFTW_FORWARD, flags);
  P.cols_forward = fftwf_plan_many_dft(1, &p, half, probe.fa, nullptr, 1, sc, probe.fa, nullptr, 1,
                                       sc, FFTW_FORWARD, flags);
  P.cols_inverse = fftwf_plan_many_dft(1, &p, half, probe.fa, nullptr, 1, sc, probe.fa, nullptr, 1,
                                       sc, FFTW_BACKWARD, flags);
  P.rows_inverse = fftwf_plan_many_dft(1, &p, inv_lines, probe.zi, nullptr, 1, sc, probe.zi,
                                       nullptr, 1, sc, FFTW_BACKWARD, flags);
  if (!P.rows_forward || !P.cols_forward || !P.cols_inverse || !P.rows_inverse)
    throw Error("correlation", "FFTW planning failed");
}

FftCorrelator::~FftCorrelator() {
  std::lock_guard lock(planner_mutex());
  for (fftwf_plan q :
       {plans_->rows_forward, plans_->cols_forward, plans_->cols_inverse, plans_->rows_inverse})
    if (q) fftwf_destroy_plan(q);
}

double FftCorrelator::load(Workspace& ws, int slot, const cv::Mat& img, int x, int y) const {
  auto& bf = *ws.b_;
  fftwf_complex* dst = slot == 0 ? bf.za : bf.zb;
  double sum = 0.0, sum2 = 0.0;
  for (int r = 0; r < n_; ++r) {
    const float* src = img.ptr<float>(y + r) + x;
    float s = 0.0f, s2 = 0.0f;  // a row in float is exact for 8-bit and ample for 16-bit
    for (int c = 0; c < n_; ++c) {
      s += src[c];
      s2 += src[c] * src[c];
    }
    sum += s;
    sum2 += s2;
  }
  const double count = static_cast<double>(n_) * n_;
  const double mean = sum / count;
  const double var = std::max(0.0, (sum2 - sum * mean) / (count - 1.0));
  const auto m = static_cast<float>(mean);
  for (int q = 0; q < bf.pairs; ++q) {
    fftwf_complex* line = dst + static_cast<std::size_t>(q) * bf.sc;
    const float* r0 = img.ptr<float>(y + 2 * q) + x;
    if (2 * q + 1 < n_) {
      const float* r1 = img.ptr<float>(y + 2 * q + 1) + x;
      for (int c = 0; c < n_; ++c) {
        line[c][0] = r0[c] - m;
        line[c][1] = r1[c] - m;
      }
    } else {
      for (int c = 0; c < n_; ++c) {
        line[c][0] = r0[c] - m;
        line[c][1] = 0.0f;
      }
    }
    // The in-place transform overwrote last window's padding.
    std::memset(line + n_, 0, static_cast<std::size_t>(p_ - n_) * sizeof(fftwf_complex));
  }
  // A window whose values are all equal has no texture; rounding of large constant values
  // can leave a tiny variance, which must not count as texture either.
  if (var <= 1e-10 * std::max(1.0, mean * mean)) return 0.0;
  return std::sqrt(var);
}

void FftCorrelator::correlate(Workspace& ws, double std_a, double std_b) const {
  auto& bf = *ws.b_;
  const std::size_t sc = bf.sc;
  const int half = p_ / 2 + 1;
  for (int slot = 0; slot < 2; ++slot) {
    fftwf_complex* z = slot == 0 ? bf.za : bf.zb;
    fftwf_complex* f = slot == 0 ? bf.fa : bf.fb;
    fftwf_execute_dft(plans_->rows_forward, z, z);
    // Split each packed pair into the two rows' half spectra, transposed into f.
    for (int q = 0; q < bf.pairs; ++q) {
      const fftwf_complex* line = z + q * sc;
      const int r0 = 2 * q, r1 = 2 * q + 1;
      for (int k = 0; k < half; ++k) {
        const int km = k == 0 ? 0 : p_ - k;
        const float zr = line[k][0], zi = line[k][1];
        const float mr = line[km][0], mi = -line[km][1];  // conj Z(−k)
        fftwf_complex* col = f + static_cast<std::size_t>(k) * sc;
        col[r0][0] = 0.5f * (zr + mr);
        col[r0][1] = 0.5f * (zi + mi);
        if (r1 < n_) {
          col[r1][0] = 0.5f * (zi - mi);
          col[r1][1] = -0.5f * (zr - mr);
        }
      }
    }
    // Rows n..p−1 of the padded window are zero, so are their transforms.
    for (int k = 0; k < half; ++k)
      std::memset(f + static_cast<std::size_t>(k) * sc + n_, 0,
                  static_cast<std::size_t>(p_ - n_) * sizeof(fftwf_complex));
    fftwf_execute_dft(plans_->cols_forward, f, f);
  }
  // c(s) = Σ a(n) b(n + s)  <=>  C(k) = conj(A(k)) · B(k); FFTW's round trip scales by P².
  const double scale =
      1.0 / (static_cast<double>(p_) * p_ * static_cast<double>(n_) * n_ * std_a * std_b);
  const auto kk = static_cast<float>(scale);
  for (int line = 0; line < half; ++line) {
    fftwf_complex* fa = bf.fa + static_cast<std::size_t>(line) * sc;
    const fftwf_complex* fb = bf.fb + static_cast<std::size_t>(line) * sc;
    for (int i = 0; i < p_; ++i) {
      const float ar = fa[i][0], ai = fa[i][1], br = fb[i][0], bi = fb[i][1];
      fa[i][0] = (ar * br + ai * bi) * kk;
      fa[i][1] = (ar * bi - ai * br) * kk;
    }
  }
  fftwf_execute_dft(plans_->cols_inverse, bf.fa, bf.fa);
  // Row y of the plane has the Hermitian spectrum G(kx) = fa[kx][y], kx <= p/2. Two rows y1,
  // y2 go into one line H(kx) = G1(kx) + i G2(kx) over the full kx range.
  const auto& rows = plans_->lag_rows;
  const int lines = static_cast<int>(rows.size() + 1) / 2;
  for (int q = 0; q < lines; ++q) {
    const int y1 = rows[2 * q];
    const int y2 = 2 * q + 1 < static_cast<int>(rows.size()) ? rows[2 * q + 1] : -1;
    fftwf_complex* h = bf.zi + static_cast<std::size_t>(q) * sc;
    for (int kx = 0; kx < p_; ++kx) {
      const bool upper = kx >= half;
      const int src = upper ? p_ - kx : kx;
      const fftwf_complex* col = bf.fa + static_cast<std::size_t>(src) * sc;
      const float g1r = col[y1][0], g1i = upper ? -col[y1][1] : col[y1][1];
      float g2r = 0.0f, g2i = 0.0f;
      if (y2 >= 0) {
        g2r = col[y2][0];
        g2i = upper ? -col[y2][1] : col[y2][1];
      }
      h[kx][0] = g1r - g2i;
      h[kx][1] = g1i + g2r;
    }
  }
  fftwf_execute_dft(plans_->rows_inverse, bf.zi, bf.zi);
  for (int q = 0; q < lines; ++q) {
    const int y1 = rows[2 * q];
    const int y2 = 2 * q + 1 < static_cast<int>(rows.size()) ? rows[2 * q + 1] : -1;
    const fftwf_complex* h = bf.zi + static_cast<std::size_t>(q) * sc;
    float* o1 = bf.plane + static_cast<std::size_t>(y1) * bf.sr;
    for (int x = 0; x < p_; ++x) o1[x] = h[x][0];
    if (y2 >= 0) {
      float* o2 = bf.plane + static_cast<std::size_t>(y2) * bf.sr;
      for (int x = 0; x < p_; ++x) o2[x] = h[x][1];
    }
  }
}

float FftCorrelator::value(const Workspace& ws, int sx, int sy) const {
  const int ix = sx < 0 ? sx + p_ : sx;
  return row(ws, sy)[ix];
}

const float* FftCorrelator::row(const Workspace& ws, int sy) const {
  const int iy = sy < 0 ? sy + p_ : sy;
  return ws.b_->plane + static_cast<std::size_t>(iy) * ws.b_->sr;
}

}  // namespace gd::piv
