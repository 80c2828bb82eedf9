#include "core/h5_file.hpp"

#include <H5Cpp.h>

#include <cerrno>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/checked_file.hpp"
#include "core/error.hpp"
#include "core/io_error.hpp"
#include "core/output_set.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

enum TypeTag : int { kF64, kF32, kI32, kI64, kU8, kU16, kU32 };

template <class T>
constexpr int tag_of() {
  if constexpr (std::is_same_v<T, double>) return kF64;
  if constexpr (std::is_same_v<T, float>) return kF32;
  if constexpr (std::is_same_v<T, std::int32_t>) return kI32;
  if constexpr (std::is_same_v<T, std::int64_t>) return kI64;
  if constexpr (std::is_same_v<T, std::uint8_t>) return kU8;
  if constexpr (std::is_same_v<T, std::uint16_t>) return kU16;
  if constexpr (std::is_same_v<T, std::uint32_t>) return kU32;
}

const H5::PredType& pred(int tag) {
  switch (tag) {
    case kF64:
      return H5::PredType::NATIVE_DOUBLE;
    case kF32:
      return H5::PredType::NATIVE_FLOAT;
    case kI32:
      return H5::PredType::NATIVE_INT32;
    case kI64:
      return H5::PredType::NATIVE_INT64;
    case kU8:
      return H5::PredType::NATIVE_UINT8;
    case kU16:
      return H5::PredType::NATIVE_UINT16;
    default:
      return H5::PredType::NATIVE_UINT32;
  }
}

std::vector<hsize_t> to_hsize(const H5Dims& d) {
  return {d.begin(), d.end()};
}

std::size_t product(const H5Dims& d) {
  std::size_t n = 1;
  for (auto v : d) n *= v;
  return n;
}

void ensure_groups(H5::H5File& f, const std::string& name) {
  std::size_t pos = 0;
  while ((pos = name.find('/', pos + 1)) != std::string::npos) {
    const std::string g = name.substr(0, pos);
    if (g.empty() || g == "/") continue;
    if (!f.nameExists(g)) f.createGroup(g);
  }
}

// Calls fn(H5Object&) on the root, a group or a dataset (H5Object's destructor is protected,
// so the concrete object lives on this frame).
template <class F>
auto with_object(H5::H5File& f, const std::string& object, F&& fn) {
  if (object.empty() || object == "/") return fn(static_cast<H5::H5Object&>(f));
  if (f.childObjType(object) == H5O_TYPE_GROUP) {
    H5::Group g = f.openGroup(object);
    return fn(static_cast<H5::H5Object&>(g));
  }
  H5::DataSet d = f.openDataSet(object);
  return fn(static_cast<H5::H5Object&>(d));
}

void set_string_attr(H5::H5Object& obj, const std::string& name, const std::string& value) {
  const H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  if (obj.attrExists(name)) obj.removeAttr(name);
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value);
}

void set_number_attr(H5::H5Object& obj, const std::string& name, double value) {
  if (obj.attrExists(name)) obj.removeAttr(name);
  H5::Attribute a =
      obj.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_DOUBLE, &value);
}

// HDF5 reports through its own exception type; turn it into ours, naming the file.
template <class F>
auto guarded(const std::string& where, F&& f) {
  try {
    return f();
  } catch (const H5::Exception& e) {
    throw Error(where, "HDF5: " + e.getDetailMsg());
  }
}

// The same for writes: a failed write says why in strerror's words (a full disk, a lost
// permission) when the file system tells, rather than HDF5's "H5Dwrite failed".
template <class F>
auto guarded_write(const std::string& where, const fs::path& file, F&& f) {
  errno = 0;
  try {
    return f();
  } catch (const H5::Exception& e) {
    const int err = errno;
    throw Error(where,
                write_failure_reason(file, err == ENOENT ? 0 : err, "HDF5: " + e.getDetailMsg()));
  }
}

// Closes an HDF5 file id without throwing or printing (error paths, destructors).
herr_t close_quietly(hid_t id) {
  herr_t rc = -1;
  H5E_BEGIN_TRY {
    rc = H5Fclose(id);
  }
  H5E_END_TRY;
  return rc;
}

}  // namespace

// ---------------------------------------------------------------- H5Appender

H5Appender::H5Appender(std::unique_ptr<H5::DataSet> ds, H5Dims row_dims, int type_tag,
                       std::string where)
    : ds_(std::move(ds)),
      row_dims_(std::move(row_dims)),
      type_tag_(type_tag),
      where_(std::move(where)) {}
H5Appender::H5Appender(H5Appender&&) noexcept = default;
H5Appender::~H5Appender() {
  // Closing flushes the chunk cache, which fails on a full disk: close quietly (H5Cpp's own
  // destructor prints) and let the object go with an id that is no longer valid.
  if (!ds_) return;
  const hid_t id = ds_->getId();
  if (H5Iis_valid(id) > 0) {
    H5E_BEGIN_TRY {
      H5Dclose(id);
    }
    H5E_END_TRY;
  }
  H5E_BEGIN_TRY {
    ds_.reset();
  }
  H5E_END_TRY;
}

void H5Appender::append_raw(const void* data, std::size_t n, int type_tag) {
  if (type_tag != type_tag_) throw Error(where_, "appended row has the wrong element type");
  if (n != product(row_dims_))
    throw Error(where_, "appended row has " + std::to_string(n) + " values, expected " +
                            std::to_string(product(row_dims_)));
  guarded_write(where_, fs::path(where_.substr(0, where_.find(": "))), [&] {
    std::vector<hsize_t> size{rows_ + 1};
    for (auto d : row_dims_) size.push_back(d);
    ds_->extend(size.data());
    H5::DataSpace file_space = ds_->getSpace();
    std::vector<hsize_t> start(size.size(), 0), count = size;
    start[0] = rows_;
    count[0] = 1;
    file_space.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
    H5::DataSpace mem_space(static_cast<int>(count.size()), count.data());
    ds_->write(data, pred(type_tag), mem_space, file_space);
  });
  ++rows_;
}

template <class T>
void H5Appender::append(std::span<const T> row) {
  append_raw(row.data(), row.size(), tag_of<T>());
}

// ---------------------------------------------------------------- H5Writer

H5Writer::H5Writer(const fs::path& path, const Provenance& p)
    : path_(path, AtomicPath::Kind::File, false, p.outputs.get()) {
  H5::Exception::dontPrint();
  guarded_write(path.string(), path_.partial(), [&] {
    // Closing the file closes what is still open in it (appenders), so commit() can read the
    // finished file back.
    H5::FileAccPropList access;
    access.setFcloseDegree(H5F_CLOSE_STRONG);
    file_ = std::make_unique<H5::H5File>(path_.partial().string(), H5F_ACC_TRUNC,
                                         H5::FileCreatPropList::DEFAULT, access);
    set_string_attr(*file_, kAttrTool, p.tool);
    set_string_attr(*file_, kAttrVersion, p.version);
    set_string_attr(*file_, kAttrCommand, p.command_line);
    set_string_attr(*file_, kAttrCalibration, p.calibration.to_json().dump());
    set_number_attr(*file_, kAttrMmPerPx,
                    p.calibration.has_scale() ? p.calibration.mm_per_px : NAN);
    set_number_attr(*file_, kAttrFps, p.calibration.has_fps() ? p.calibration.fps : NAN);
    for (const auto& [k, v] : p.extra) set_string_attr(*file_, k, v);
  });
}

H5Writer::~H5Writer() {
  // Close before the AtomicPath removes the uncommitted partial. Never throw here: this runs
  // while unwinding from a failed write, e.g. on a full disk.
  release_file();
}

void H5Writer::release_file() noexcept {
  if (!file_) return;
  // This file is being discarded. A close that fails (a full disk cannot take the metadata) and
  // is retried crashes inside HDF5, so give the closing flush room first: empty the partial.
  std::error_code ec;
  fs::resize_file(path_.partial(), 0, ec);
  const hid_t id = file_->getId();
  // H5File's own destructor would retry a failed close and print; close the id ourselves and
  // let the C++ object go with an id that is no longer valid.
  if (H5Iis_valid(id) > 0) close_quietly(id);
  H5E_BEGIN_TRY {
    file_.reset();
  }
  H5E_END_TRY;
}

void H5Writer::write_raw(const std::string& name, const void* data, std::size_t n,
                         const H5Dims& dims_in, const std::string& units, int tag) {
  const H5Dims dims = dims_in.empty() ? H5Dims{n} : dims_in;
  if (product(dims) != n)
    throw Error(path().string() + ": " + name, "data size does not match its dimensions");
  guarded_write(path().string() + ": " + name, path_.partial(), [&] {
    ensure_groups(*file_, name);
    const auto hd = to_hsize(dims);
    H5::DataSpace space(static_cast<int>(hd.size()), hd.data());
    H5::DSetCreatPropList props;
    if (n >= 4096) {  // compress large arrays; small ones are not worth the chunk overhead
      std::vector<hsize_t> chunk = hd;
      chunk[0] = std::max<hsize_t>(
          1, std::min<hsize_t>(hd[0], (1u << 16) / std::max<std::size_t>(1, n / hd[0])));
      props.setChunk(static_cast<int>(chunk.size()), chunk.data());
      props.setDeflate(4);
    }
    H5::DataSet ds = file_->createDataSet(name, pred(tag), space, props);
    if (n) ds.write(data, pred(tag));
    set_string_attr(ds, "units", units);
  });
}

template <class T>
void H5Writer::write(const std::string& name, std::span<const T> data, const H5Dims& dims,
                     const std::string& units) {
  write_raw(name, data.data(), data.size(), dims, units, tag_of<T>());
}

H5Appender H5Writer::make_appender(const std::string& name, const H5Dims& row_dims,
                                   const std::string& units, int tag) {
  return guarded_write(path().string() + ": " + name, path_.partial(), [&] {
    ensure_groups(*file_, name);
    std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{1};
    for (auto d : row_dims) {
      dims.push_back(d);
      maxdims.push_back(d);
      chunk.push_back(std::max<unsigned long long>(1, d));
    }
    // Small rows (scalars per frame) are chunked many rows together, about 64 KiB per chunk;
    // a chunk per row would make long series slow and large.
    const std::size_t row_bytes = std::max<std::size_t>(1, product(row_dims)) * pred(tag).getSize();
    chunk[0] = std::max<hsize_t>(1, (64u << 10) / row_bytes);
    H5::DataSpace space(static_cast<int>(dims.size()), dims.data(), maxdims.data());
    H5::DSetCreatPropList props;
    props.setChunk(static_cast<int>(chunk.size()), chunk.data());
    props.setDeflate(4);
    auto ds = std::make_unique<H5::DataSet>(file_->createDataSet(name, pred(tag), space, props));
    set_string_attr(*ds, "units", units);
    return H5Appender(std::move(ds), row_dims, tag, path().string() + ": " + name);
  });
}

template <class T>
H5Appender H5Writer::appender(const std::string& name, const H5Dims& row_dims,
                              const std::string& units) {
  return make_appender(name, row_dims, units, tag_of<T>());
}

void H5Writer::copy(const H5Reader& from, const std::string& name) {
  const std::string where = path().string() + ": " + name;
  if (!from.has(name)) throw Error(from.path_.string() + ": " + name, "no such object to copy");
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  const herr_t rc =
      H5Ocopy(from.file_->getId(), name.c_str(), file_->getId(), name.c_str(), H5P_DEFAULT, lcpl);
  H5Pclose(lcpl);
  if (rc < 0)
    throw Error(where,
                write_failure_reason(path_.partial(), 0,
                                     "HDF5: copying from " + from.path_.string() + " failed"));
}

void H5Writer::attribute(const std::string& object, const std::string& name,
                         const std::string& value) {
  guarded_write(path().string() + ": " + object, path_.partial(), [&] {
    with_object(*file_, object, [&](H5::H5Object& o) { set_string_attr(o, name, value); });
  });
}

void H5Writer::attribute(const std::string& object, const std::string& name, double value) {
  guarded_write(path().string() + ": " + object, path_.partial(), [&] {
    with_object(*file_, object, [&](H5::H5Object& o) { set_number_attr(o, name, value); });
  });
}

void H5Writer::commit() {
  const std::string where = path().string();
  // Flush first: on a full disk the metadata written at close is what fails, and the errno of
  // that write is the reason to report.
  errno = 0;
  herr_t rc = -1;
  H5E_BEGIN_TRY {
    rc = H5Fflush(file_->getId(), H5F_SCOPE_GLOBAL);
  }
  H5E_END_TRY;
  int err = rc < 0 ? errno : 0;
  if (rc < 0) {
    // The file is lost; a failing close would crash on the retry (see release_file).
    release_file();
    throw Error(where, write_failure_reason(path_.partial(), err, "HDF5: writing failed"));
  }
  const hid_t id = file_->getId();
  if (close_quietly(id) < 0) {
    err = errno;
    // A second close of this id crashes inside HDF5, and H5File's destructor would make one:
    // abandon the wrapper (a few bytes, on a path that ends the run with an error).
    if (H5Iis_valid(id) > 0) static_cast<void>(file_.release());
    file_.reset();
    throw Error(where, write_failure_reason(path_.partial(), err, "HDF5: closing the file failed"));
  }
  H5E_BEGIN_TRY {
    file_.reset();
  }
  H5E_END_TRY;
  // Read back what was written: a file HDF5 cannot open must never get the final name.
  hid_t check = -1;
  H5E_BEGIN_TRY {
    check = H5Fopen(path_.partial().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  }
  H5E_END_TRY;
  if (check < 0)
    throw Error(where,
                write_failure_reason(path_.partial(), 0, "the written HDF5 file is unreadable"));
  close_quietly(check);
  sync_file_checked(path_.partial(), where);
  path_.commit();
}

// ---------------------------------------------------------------- H5Reader

H5Reader::H5Reader(const fs::path& path) : path_(path) {
  H5::Exception::dontPrint();
  if (!fs::exists(path)) throw Error(path.string(), "no such file");
  guarded(path.string(), [&] {
    if (!H5::H5File::isHdf5(path.string())) throw Error(path.string(), "not an HDF5 file");
    file_ = std::make_unique<H5::H5File>(path.string(), H5F_ACC_RDONLY);
  });
}

H5Reader::~H5Reader() = default;

bool H5Reader::has(const std::string& name) const {
  return guarded(path_.string(), [&] {
    // nameExists fails when an intermediate group is missing; walk it level by level.
    std::size_t pos = 0;
    while ((pos = name.find('/', pos + 1)) != std::string::npos)
      if (!file_->nameExists(name.substr(0, pos))) return false;
    return file_->nameExists(name);
  });
}

H5Dims H5Reader::dims(const std::string& name) const {
  return guarded(path_.string() + ": " + name, [&] {
    if (!has(name)) throw Error(path_.string() + ": " + name, "no such dataset");
    H5::DataSpace s = file_->openDataSet(name).getSpace();
    std::vector<hsize_t> d(static_cast<std::size_t>(s.getSimpleExtentNdims()));
    s.getSimpleExtentDims(d.data());
    return H5Dims(d.begin(), d.end());
  });
}

void H5Reader::read_raw(const std::string& name, void* out, std::size_t, int tag) const {
  guarded(path_.string() + ": " + name, [&] { file_->openDataSet(name).read(out, pred(tag)); });
}

template <class T>
std::vector<T> H5Reader::read(const std::string& name) const {
  std::vector<T> v(product(dims(name)));
  if (!v.empty()) read_raw(name, v.data(), v.size(), tag_of<T>());
  return v;
}

bool H5Reader::has_attribute(const std::string& object, const std::string& name) const {
  return guarded(path_.string(), [&] {
    return with_object(*file_, object, [&](H5::H5Object& o) { return o.attrExists(name); });
  });
}

std::string H5Reader::string_attribute(const std::string& object, const std::string& name) const {
  return guarded(path_.string() + ": " + object + "@" + name, [&] {
    return with_object(*file_, object, [&](H5::H5Object& o) {
      H5::Attribute a = o.openAttribute(name);
      std::string s;
      a.read(a.getStrType(), s);
      return s;
    });
  });
}

double H5Reader::number_attribute(const std::string& object, const std::string& name) const {
  return guarded(path_.string() + ": " + object + "@" + name, [&] {
    return with_object(*file_, object, [&](H5::H5Object& o) {
      double v = 0;
      o.openAttribute(name).read(H5::PredType::NATIVE_DOUBLE, &v);
      return v;
    });
  });
}

#define GD_H5_INSTANTIATE(T)                                                              \
  template void H5Writer::write<T>(const std::string&, std::span<const T>, const H5Dims&, \
                                   const std::string&);                                   \
  template H5Appender H5Writer::appender<T>(const std::string&, const H5Dims&,            \
                                            const std::string&);                          \
  template void H5Appender::append<T>(std::span<const T>);                                \
  template std::vector<T> H5Reader::read<T>(const std::string&) const;
GD_H5_INSTANTIATE(double)
GD_H5_INSTANTIATE(float)
GD_H5_INSTANTIATE(std::int32_t)
GD_H5_INSTANTIATE(std::int64_t)
GD_H5_INSTANTIATE(std::uint8_t)
GD_H5_INSTANTIATE(std::uint16_t)
GD_H5_INSTANTIATE(std::uint32_t)
#undef GD_H5_INSTANTIATE

}  // namespace gd
