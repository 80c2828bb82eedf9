#pragma once
// HDF5 output and input. Every dataset carries a `units` attribute; the root carries the
// provenance (tool, version, command_line, calibration). Writing is atomic (`.partial`).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/atomic_path.hpp"
#include "core/provenance.hpp"

namespace H5 {
class H5File;
class DataSet;
}  // namespace H5

namespace gd {

using H5Dims = std::vector<unsigned long long>;

// A dataset whose first dimension grows row by row (chunked, compressed), so a tool that
// streams a video writes each frame's result as it goes instead of holding them all.
class H5Appender {
 public:
  H5Appender(H5Appender&&) noexcept;
  ~H5Appender();
  template <class T>
  void append(std::span<const T> row);
  unsigned long long rows() const { return rows_; }

 private:
  friend class H5Writer;
  H5Appender(std::unique_ptr<H5::DataSet> ds, H5Dims row_dims, int type_tag, std::string where);
  void append_raw(const void* data, std::size_t n, int type_tag);
  std::unique_ptr<H5::DataSet> ds_;
  H5Dims row_dims_;
  int type_tag_;
  unsigned long long rows_ = 0;
  std::string where_;
};

class H5Reader;

class H5Writer {
 public:
  H5Writer(const std::filesystem::path& path, const Provenance& provenance);
  ~H5Writer();
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  // `name` may hold groups ("fields/u"); missing groups are created. dims.empty() = 1-D.
  template <class T>
  void write(const std::string& name, std::span<const T> data, const H5Dims& dims,
             const std::string& units);
  template <class T>
  void write(const std::string& name, const std::vector<T>& data, const std::string& units) {
    write<T>(name, std::span<const T>(data), {data.size()}, units);
  }
  template <class T>
  H5Appender appender(const std::string& name, const H5Dims& row_dims, const std::string& units);

  // Copies an object of another file (a dataset, or a group with everything below it), with its
  // attributes, to the same name here; the stored (compressed) chunks are copied as they are.
  void copy(const H5Reader& from, const std::string& name);

  // Attributes on an existing object ("/" = root).
  void attribute(const std::string& object, const std::string& name, const std::string& value);
  void attribute(const std::string& object, const std::string& name, double value);

  void commit();
  const std::filesystem::path& path() const { return path_.final_path(); }

 private:
  void write_raw(const std::string& name, const void* data, std::size_t n, const H5Dims& dims,
                 const std::string& units, int type_tag);
  H5Appender make_appender(const std::string& name, const H5Dims& row_dims,
                           const std::string& units, int type_tag);
  void release_file() noexcept;
  AtomicPath path_;
  std::unique_ptr<H5::H5File> file_;
};

class H5Reader {
 public:
  explicit H5Reader(const std::filesystem::path& path);
  ~H5Reader();
  bool has(const std::string& name) const;
  H5Dims dims(const std::string& name) const;
  // Converts on read to the requested type.
  template <class T>
  std::vector<T> read(const std::string& name) const;
  std::string string_attribute(const std::string& object, const std::string& name) const;
  double number_attribute(const std::string& object, const std::string& name) const;
  bool has_attribute(const std::string& object, const std::string& name) const;

 private:
  friend class H5Writer;  // copy()
  void read_raw(const std::string& name, void* out, std::size_t n, int type_tag) const;
  std::filesystem::path path_;
  std::unique_ptr<H5::H5File> file_;
};

// For HDF5 files written with the C++ API outside H5Writer (the MAT v7.3 writer): the steps that
// keep a full disk from crashing libhdf5 1.10, whose metadata cache can neither flush nor close a
// file again once a flush failed ("slist already enabled?"), and crashes on the retry.
// After a failed write: the file's remaining writes go to an anonymous in-memory file.
void h5_redirect_to_memory(std::int64_t file_id) noexcept;
// A file being discarded: its writes to memory, its open objects closed, then the file. True
// when the id is gone (otherwise leave its C++ wrapper unreleased: its destructor would crash).
bool h5_discard(std::int64_t file_id) noexcept;
// Before the final flush: closes the file's open objects (their chunk caches are written) and
// reserves disk blocks for the metadata flush. 0, or the errno that says why it cannot be done.
int h5_prepare_commit(std::int64_t file_id) noexcept;

// Root attribute names every writer sets (tests and `validate` look them up).
inline constexpr const char* kAttrTool = "tool";
inline constexpr const char* kAttrVersion = "version";
inline constexpr const char* kAttrCommand = "command_line";
inline constexpr const char* kAttrCalibration = "calibration";  // JSON text
inline constexpr const char* kAttrMmPerPx = "mm_per_px";
inline constexpr const char* kAttrFps = "fps";

}  // namespace gd
