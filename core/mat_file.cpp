#include "core/mat_file.hpp"

#include <fcntl.h>
#include <matio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <functional>
#include <numeric>

#include "core/checked_file.hpp"
#include "core/error.hpp"
#include "core/io_error.hpp"
#include "core/output_set.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

// matio reports through its log (stderr by default): our errors say it in one line instead.
void quiet_log(int /*level*/, char* /*message*/) {}

void silence_matio() {
  Mat_LogInitFunc("granudrop", quiet_log);
}

mat_t* as_mat(void* p) {
  return static_cast<mat_t*>(p);
}

struct VarFree {
  void operator()(matvar_t* v) const noexcept { Mat_VarFree(v); }
};
using Var = std::unique_ptr<matvar_t, VarFree>;

std::vector<std::size_t> dims_of(const matvar_t& v) {
  return {v.dims, v.dims + v.rank};
}

// A numeric or logical matvar's elements as double.
std::vector<double> to_double(const matvar_t& v, const std::string& where) {
  if (v.isComplex) throw Error(where, "a complex array (expected a real one)");
  std::size_t n = 1;
  for (int k = 0; k < v.rank; ++k) n *= v.dims[k];
  std::vector<double> out(n);
  if (n == 0) return out;
  if (!v.data) throw Error(where, "no data");
  const auto convert = [&](auto tag) {
    using T = decltype(tag);
    const T* p = static_cast<const T*>(v.data);
    for (std::size_t k = 0; k < n; ++k) out[k] = static_cast<double>(p[k]);
  };
  switch (v.class_type) {
    case MAT_C_DOUBLE:
      convert(double{});
      break;
    case MAT_C_SINGLE:
      convert(float{});
      break;
    case MAT_C_INT8:
      convert(std::int8_t{});
      break;
    case MAT_C_UINT8:
      convert(std::uint8_t{});
      break;
    case MAT_C_INT16:
      convert(std::int16_t{});
      break;
    case MAT_C_UINT16:
      convert(std::uint16_t{});
      break;
    case MAT_C_INT32:
      convert(std::int32_t{});
      break;
    case MAT_C_UINT32:
      convert(std::uint32_t{});
      break;
    case MAT_C_INT64:
      convert(std::int64_t{});
      break;
    case MAT_C_UINT64:
      convert(std::uint64_t{});
      break;
    default:
      throw Error(where, "not a numeric array");
  }
  return out;
}

}  // namespace

MatVersion parse_mat_version(const std::string& text) {
  if (text == "5") return MatVersion::V5;
  if (text == "7.3") return MatVersion::V73;
  throw UsageError("--mat-version: " + text + ": give 5 or 7.3");
}

const char* mat_version_name(MatVersion v) {
  return v == MatVersion::V5 ? "5" : "7.3";
}

std::size_t MatArray::numel() const {
  return std::accumulate(dims.begin(), dims.end(), std::size_t{1}, std::multiplies<>());
}

void MatWriter::Closer::operator()(void* mat) const noexcept {
  if (mat) Mat_Close(as_mat(mat));
}

MatWriter::MatWriter(const fs::path& path, MatVersion version, OutputSet* outputs)
    : path_(path, AtomicPath::Kind::File, false, outputs) {
  silence_matio();
  errno = 0;
  mat_t* m = Mat_CreateVer(path_.partial().c_str(), nullptr,
                           version == MatVersion::V5 ? MAT_FT_MAT5 : MAT_FT_MAT73);
  if (!m) fail("cannot create the MAT-file", errno);
  mat_.reset(m);
}

MatWriter::~MatWriter() {
  mat_.reset();  // closed before the AtomicPath removes an uncommitted partial
}

void MatWriter::fail(const std::string& what, int err) {
  mat_.reset();
  // The reason first: without an errno it is diagnosed from the partial, which discard removes.
  const std::string reason = write_failure_reason(path_.partial(), err, what);
  path_.discard();
  throw Error(path_.final_path().string(), reason);
}

void MatWriter::reserve(std::uintmax_t bytes, const std::string& what) {
  // matio writes through a buffered FILE (v5) or HDF5 (v7.3) and does not report a full disk:
  // the room for what comes next is allocated first (the size unchanged), so a full disk fails
  // here, naming itself, instead of leaving a short file.
  const int fd = ::open(path_.partial().c_str(), O_WRONLY);
  if (fd < 0) fail(what, errno);
  struct stat st {};
  int err = 0;
  if (fstat(fd, &st) == 0 &&
      fallocate(fd, FALLOC_FL_KEEP_SIZE, st.st_size, static_cast<off_t>(bytes + (64u << 10))) != 0)
    err = errno;
  ::close(fd);
  // A file system without fallocate reserves nothing; the read-back in commit() still checks.
  if (err == ENOSPC || err == EDQUOT) fail(what, err);
}

void MatWriter::write(const std::string& name, const std::vector<double>& data,
                      const std::vector<std::size_t>& dims) {
  std::vector<std::size_t> d = dims;
  while (d.size() < 2) d.push_back(1);
  std::size_t n = 1;
  for (auto k : d) n *= k;
  if (n != data.size())
    throw Error(path_.final_path().string() + ": " + name, "dimensions do not match the data");
  // matio does not change the data it writes; it only takes a non-const pointer.
  Var v(Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, static_cast<int>(d.size()),
                      d.data(), const_cast<double*>(data.data()), MAT_F_DONT_COPY_DATA));
  if (!v) throw Error(path_.final_path().string() + ": " + name, "matio cannot make the variable");
  // zlib's worst case is a little above the raw size.
  reserve(n * sizeof(double) * 101 / 100 + 1024, "writing variable '" + name + "' failed");
  errno = 0;
  if (Mat_VarWrite(as_mat(mat_.get()), v.get(), MAT_COMPRESSION_ZLIB) != 0)
    fail("writing variable '" + name + "' failed", errno);
  names_.push_back(name);
}

void MatWriter::write_text(const std::string& name, const std::string& text) {
  std::size_t d[2] = {1, text.size()};
  Var v(Mat_VarCreate(name.c_str(), MAT_C_CHAR, MAT_T_UINT8, 2, d, const_cast<char*>(text.data()),
                      MAT_F_DONT_COPY_DATA));
  if (!v) throw Error(path_.final_path().string() + ": " + name, "matio cannot make the variable");
  reserve(2 * text.size() + 1024, "writing variable '" + name + "' failed");
  errno = 0;
  if (Mat_VarWrite(as_mat(mat_.get()), v.get(), MAT_COMPRESSION_NONE) != 0)
    fail("writing variable '" + name + "' failed", errno);
  names_.push_back(name);
}

void MatWriter::commit() {
  errno = 0;
  const int rc = Mat_Close(as_mat(mat_.release()));
  if (rc != 0) fail("closing the MAT-file failed", errno);
  // Read back: a file matio cannot list must never get the final name.
  try {
    const MatReader back(path_.partial());
    for (const auto& n : names_)
      if (!back.has(n)) throw Error(path_.final_path().string(), "variable '" + n + "' is lost");
  } catch (const Error& e) {
    path_.discard();
    throw Error(path_.final_path().string(),
                "the written MAT-file is unreadable (" + e.reason() + ")");
  }
  sync_file_checked(path_.partial(), path_.final_path().string());
  path_.commit();
}

void MatReader::Closer::operator()(void* mat) const noexcept {
  if (mat) Mat_Close(as_mat(mat));
}

MatReader::MatReader(const fs::path& path) : path_(path) {
  silence_matio();
  if (!fs::exists(path)) throw Error(path.string(), "no such file");
  mat_t* m = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!m) throw Error(path.string(), "not a MATLAB MAT-file (v4, v5 or v7.3) that matio can read");
  mat_.reset(m);
}

MatReader::~MatReader() = default;

MatVersion MatReader::version() const {
  return Mat_GetVersion(as_mat(mat_.get())) == MAT_FT_MAT73 ? MatVersion::V73 : MatVersion::V5;
}

bool MatReader::has(const std::string& name) const {
  const Var v(Mat_VarReadInfo(as_mat(mat_.get()), name.c_str()));
  return v != nullptr;
}

MatArray MatReader::read(const std::string& name) const {
  const std::string where = path_.string() + ": " + name;
  const Var v(Mat_VarRead(as_mat(mat_.get()), name.c_str()));
  if (!v) throw Error(where, "no such variable");
  return {to_double(*v, where), dims_of(*v)};
}

MatArray MatReader::read_field(const std::string& name, const std::string& field) const {
  const std::string where = path_.string() + ": " + name + "." + field;
  const Var v(Mat_VarRead(as_mat(mat_.get()), name.c_str()));
  if (!v) throw Error(path_.string() + ": " + name, "no such variable");
  if (v->class_type != MAT_C_STRUCT) throw Error(path_.string() + ": " + name, "not a struct");
  // The field belongs to the struct: freed with it.
  const matvar_t* f = Mat_VarGetStructFieldByName(v.get(), field.c_str(), 0);
  if (!f) throw Error(where, "no such field");
  return {to_double(*f, where), dims_of(*f)};
}

std::string MatReader::read_text(const std::string& name) const {
  const std::string where = path_.string() + ": " + name;
  const Var v(Mat_VarRead(as_mat(mat_.get()), name.c_str()));
  if (!v) throw Error(where, "no such variable");
  if (v->class_type != MAT_C_CHAR) throw Error(where, "not text");
  std::size_t n = 1;
  for (int k = 0; k < v->rank; ++k) n *= v->dims[k];
  if (n == 0) return {};
  if (v->data_size == 1) return {static_cast<const char*>(v->data), n};
  // MATLAB's own char is UTF-16 (as matio reads v7.3 text): ASCII is what we write.
  if (v->data_size != 2)
    throw Error(where, "text of " + std::to_string(v->data_size) + "-byte chars");
  const auto* p = static_cast<const std::uint16_t*>(v->data);
  std::string s(n, '?');
  for (std::size_t k = 0; k < n; ++k)
    if (p[k] < 128) s[k] = static_cast<char>(p[k]);
  return s;
}

}  // namespace gd
