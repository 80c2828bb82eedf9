#pragma once
// MATLAB MAT-files through matio (Debian's libmatio): version 5 (MATLAB, Octave and
// scipy.io.loadmat read it; 2 GiB per variable) and 7.3 (HDF5 inside; what MATLAB needs for larger
// variables). Arrays are column-major as MATLAB stores them: element (i0, i1, i2) of dims
// (d0, d1, d2) sits at i0 + d0 (i1 + d1 i2). Errors name the file (and the variable).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/atomic_path.hpp"

namespace gd {

class OutputSet;

enum class MatVersion { V5, V73 };
// "5" or "7.3" (the CLI's --mat-version); gd::UsageError otherwise.
MatVersion parse_mat_version(const std::string& text);
const char* mat_version_name(MatVersion v);

struct MatArray {
  std::vector<double> data;       // column-major
  std::vector<std::size_t> dims;  // MATLAB's size(): at least two
  std::size_t numel() const;
};

// Written to a partial and renamed on commit() (in `outputs` when given); a write that fails
// (a full disk) throws naming the file, and nothing is left under its name.
class MatWriter {
 public:
  MatWriter(const std::filesystem::path& path, MatVersion version, OutputSet* outputs = nullptr);
  ~MatWriter();
  MatWriter(const MatWriter&) = delete;
  MatWriter& operator=(const MatWriter&) = delete;
  // A double array (zlib-compressed).
  void write(const std::string& name, const std::vector<double>& column_major,
             const std::vector<std::size_t>& dims);
  // A char row vector.
  void write_text(const std::string& name, const std::string& text);
  // Closes the file, reads it back (every variable's header) and renames it to its name.
  void commit();

 private:
  struct Closer {
    void operator()(void* mat) const noexcept;
  };
  [[noreturn]] void fail(const std::string& what, int err);
  void reserve(std::uintmax_t bytes, const std::string& what);
  AtomicPath path_;
  std::unique_ptr<void, Closer> mat_;  // mat_t
  std::vector<std::string> names_;
};

class MatReader {
 public:
  explicit MatReader(const std::filesystem::path& path);
  ~MatReader();
  MatReader(const MatReader&) = delete;
  MatReader& operator=(const MatReader&) = delete;
  MatVersion version() const;
  bool has(const std::string& name) const;
  // A real numeric or logical array, converted to double.
  MatArray read(const std::string& name) const;
  // Field `field` of the 1×1 struct `name` (MATPIV's polymask.mat: maske.msk).
  MatArray read_field(const std::string& name, const std::string& field) const;
  std::string read_text(const std::string& name) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Closer {
    void operator()(void* mat) const noexcept;
  };
  std::filesystem::path path_;
  std::unique_ptr<void, Closer> mat_;  // mat_t
};

}  // namespace gd
