#include "core/h5_file.hpp"

#include <H5Cpp.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/checked_file.hpp"
#include "core/error.hpp"
#include "core/io_error.hpp"
#include "core/output_set.hpp"

namespace gd {

namespace fs = std::filesystem;
static_assert(std::is_same_v<hid_t, std::int64_t>, "h5_discard and friends take hid_t as int64");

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

// Points a file that is being discarded at an anonymous in-memory file, so that what HDF5 still
// writes while closing it (metadata, chunk caches) cannot fail: on a full disk a failed H5Fclose
// leaves ids behind whose next close crashes inside libhdf5 (H5F__close, H5D_close). The partial
// on disk is removed afterwards anyway. Only for the sec2 driver, whose handle is the POSIX fd.
}  // namespace

void h5_redirect_to_memory(std::int64_t file) noexcept {
  H5E_BEGIN_TRY {
    const hid_t fapl = H5Fget_access_plist(file);
    const bool sec2 = fapl >= 0 && H5Pget_driver(fapl) == H5FD_SEC2;
    if (fapl >= 0) H5Pclose(fapl);
    void* handle = nullptr;
    if (sec2 && H5Fget_vfd_handle(file, H5P_DEFAULT, &handle) >= 0 && handle != nullptr) {
      const int fd = *static_cast<int*>(handle);
      const int mem = memfd_create("granudrop-discarded-h5", MFD_CLOEXEC);
      if (mem >= 0) {
        dup2(mem, fd);
        ::close(mem);
      }
    }
  }
  H5E_END_TRY;
}

namespace {

// The same for writes: a failed write says why in strerror's words (a full disk, a lost
// permission) when the file system tells, rather than HDF5's "H5Dwrite failed". The file is lost
// then, and its remaining writes go to memory at once (h5_redirect_to_memory): a flush that fails
// leaves libhdf5 1.10's metadata cache unable to flush or close the file ever again ("slist
// already enabled?"), and its next close, or the library's at exit, crashes.
template <class Id, class F>
auto guarded_write(const std::string& where, const fs::path& file, Id&& file_id, F&& f) {
  errno = 0;
  try {
    return f();
  } catch (const H5::Exception& e) {
    const int err = errno;
    const hid_t id = file_id();
    if (id >= 0 && H5Iis_valid(id) > 0) h5_redirect_to_memory(id);
    throw Error(where,
                write_failure_reason(file, err == ENOENT ? 0 : err, "HDF5: " + e.getDetailMsg()));
  }
}

// The metadata cache of every file this project opens at most 2 MB (libhdf5 grows it
// adaptively to 32 MB): assembling a run file from its segments touched every snapshot's object
// headers, in the segments read and the file written, and the process grew with the run's length
// (bench/RESULTS.md, "Memory over a run's length").
void limit_metadata_cache(H5::FileAccPropList& access) {
  H5AC_cache_config_t mdc;
  mdc.version = H5AC__CURR_CACHE_CONFIG_VERSION;
  H5Pget_mdc_config(access.getId(), &mdc);
  mdc.set_initial_size = true;
  mdc.initial_size = 512u << 10;
  mdc.min_size = 512u << 10;
  mdc.max_size = 2u << 20;
  H5Pset_mdc_config(access.getId(), &mdc);
}

H5::FileAccPropList small_cache_access() {
  H5::FileAccPropList access;
  limit_metadata_cache(access);
  return access;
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

// Closes every object still open in a file (appenders' datasets, groups, attributes) before the
// file itself, returning false when one failed (it is closed all the same). A file must not be
// closed under its objects: a close that fails on a full disk leaves their ids valid but
// pointing into freed memory, and the H5Dclose of an appender's destructor then crashed.
bool close_objects(hid_t file) {
  constexpr unsigned kinds =
      H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR | H5F_OBJ_LOCAL;
  bool ok = true;
  H5E_BEGIN_TRY {
    const ssize_t n = H5Fget_obj_count(file, kinds);
    if (n > 0) {
      std::vector<hid_t> ids(static_cast<std::size_t>(n));
      const ssize_t got = H5Fget_obj_ids(file, kinds, static_cast<std::size_t>(n), ids.data());
      for (ssize_t i = 0; i < got; ++i) {
        const hid_t id = ids[static_cast<std::size_t>(i)];
        herr_t rc = 0;
        switch (H5Iget_type(id)) {
          case H5I_DATASET:
            rc = H5Dclose(id);
            break;
          case H5I_GROUP:
            rc = H5Gclose(id);
            break;
          case H5I_ATTR:
            rc = H5Aclose(id);
            break;
          case H5I_DATATYPE:
            rc = H5Tclose(id);
            break;
          default:
            break;
        }
        if (rc < 0) ok = false;
      }
    } else if (n < 0) {
      ok = false;
    }
  }
  H5E_END_TRY;
  return ok;
}

// Gives the metadata flush disk blocks before it runs, so that it cannot fail for space: the holes
// inside the file (HDF5 allocates metadata addresses before it writes them, and raw chunks
// written above them leave them sparse) and, beyond its end (its size unchanged), what the
// metadata cache holds plus `extra` (what is about to be written) plus 64 KiB. Returns 0, or the
// errno when the disk has no such room (ENOSPC, EDQUOT). File systems without fallocate are left to
// the flush.
int reserve_room(hid_t file, std::uintmax_t extra) {
  size_t max_size = 0, min_clean = 0, cur_size = 0;
  int entries = 0;
  void* handle = nullptr;
  herr_t a = -1, b = -1;
  H5E_BEGIN_TRY {
    a = H5Fget_mdc_size(file, &max_size, &min_clean, &cur_size, &entries);
    b = H5Fget_vfd_handle(file, H5P_DEFAULT, &handle);
  }
  H5E_END_TRY;
  if (a < 0 || b < 0 || handle == nullptr) return 0;
  const int fd = *static_cast<int*>(handle);
  struct stat st {};
  if (fstat(fd, &st) != 0) return 0;
  const auto failed = [] { return errno == ENOSPC || errno == EDQUOT ? errno : 0; };
  if (st.st_size > 0 && fallocate(fd, 0, 0, st.st_size) != 0) return failed();
  const auto room = static_cast<off_t>(cur_size + extra + (64u << 10));
  if (fallocate(fd, FALLOC_FL_KEEP_SIZE, st.st_size, room) != 0) return failed();
  return 0;
}

// What copying an object writes, at most: its datasets' stored (compressed) bytes, and a
// kilobyte for each object's header and links.
std::uintmax_t stored_bytes(hid_t file, const std::string& name) {
  std::uintmax_t bytes = 0;
  H5E_BEGIN_TRY {
    const auto add = [](hid_t obj, const char* n, const H5O_info_t* info, void* data) -> herr_t {
      auto& total = *static_cast<std::uintmax_t*>(data);
      total += 1024;
      if (info->type == H5O_TYPE_DATASET) {
        const hid_t d = H5Dopen2(obj, n, H5P_DEFAULT);
        if (d >= 0) {
          total += H5Dget_storage_size(d);
          H5Dclose(d);
        }
      }
      return 0;
    };
    const hid_t obj = H5Oopen(file, name.c_str(), H5P_DEFAULT);
    if (obj >= 0) {
      H5Ovisit2(obj, H5_INDEX_NAME, H5_ITER_NATIVE, add, &bytes, H5O_INFO_BASIC);
      H5Oclose(obj);
    }
  }
  H5E_END_TRY;
  return bytes;
}

}  // namespace

bool h5_discard(std::int64_t id) noexcept {
  if (H5Iis_valid(id) <= 0) return true;
  h5_redirect_to_memory(id);
  close_objects(id);
  close_quietly(id);
  return H5Iis_valid(id) <= 0;
}

int h5_prepare_commit(std::int64_t id) noexcept {
  errno = 0;
  if (!close_objects(id)) return errno != 0 ? errno : EIO;
  return reserve_room(id, 0);
}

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
  // The file of this dataset. H5Iget_file_id adds a reference, given back at once: the writer
  // holds the file open for as long as its appenders live.
  const auto file_of_dataset = [this]() -> hid_t {
    hid_t f = -1;
    H5E_BEGIN_TRY {
      f = H5Iget_file_id(ds_->getId());
      if (f >= 0) H5Idec_ref(f);
    }
    H5E_END_TRY;
    return f;
  };
  guarded_write(where_, fs::path(where_.substr(0, where_.find(": "))), file_of_dataset, [&] {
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
  guarded_write(
      path.string(), path_.partial(), [this] { return file_ ? file_->getId() : -1; },
      [&] {
        // Closing the file closes what is still open in it (appenders), so commit() can read the
        // finished file back.
        H5::FileAccPropList access;
        access.setFcloseDegree(H5F_CLOSE_STRONG);
        limit_metadata_cache(access);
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
  // is retried crashes inside HDF5, so h5_discard sends its last writes to memory and closes its
  // objects before it. H5File's own destructor would retry a close that still failed, and crash:
  // abandon the wrapper then (a few bytes, on a path that ends with an error).
  if (!h5_discard(file_->getId())) {
    static_cast<void>(file_.release());
    return;
  }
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
  guarded_write(
      path().string() + ": " + name, path_.partial(), [this] { return file_->getId(); },
      [&] {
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
        // Closed here, where a failure is caught: the close writes the chunk cache, and when it
        // fails in H5Cpp's destructor it prints instead. The file is lost then: its writes go
        // to memory before anything else closes.
        try {
          if (n) ds.write(data, pred(tag));
          set_string_attr(ds, "units", units);
          ds.close();
        } catch (const H5::Exception&) {
          h5_redirect_to_memory(file_->getId());
          throw;
        }
      });
}

template <class T>
void H5Writer::write(const std::string& name, std::span<const T> data, const H5Dims& dims,
                     const std::string& units) {
  write_raw(name, data.data(), data.size(), dims, units, tag_of<T>());
}

H5Appender H5Writer::make_appender(const std::string& name, const H5Dims& row_dims,
                                   const std::string& units, int tag) {
  return guarded_write(
      path().string() + ": " + name, path_.partial(), [this] { return file_->getId(); },
      [&] {
        ensure_groups(*file_, name);
        std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{1};
        for (auto d : row_dims) {
          dims.push_back(d);
          maxdims.push_back(d);
          chunk.push_back(std::max<unsigned long long>(1, d));
        }
        // Small rows (scalars per frame) are chunked many rows together, about 64 KiB per chunk;
        // a chunk per row would make long series slow and large.
        const std::size_t row_bytes =
            std::max<std::size_t>(1, product(row_dims)) * pred(tag).getSize();
        chunk[0] = std::max<hsize_t>(1, (64u << 10) / row_bytes);
        H5::DataSpace space(static_cast<int>(dims.size()), dims.data(), maxdims.data());
        H5::DSetCreatPropList props;
        props.setChunk(static_cast<int>(chunk.size()), chunk.data());
        props.setDeflate(4);
        auto ds =
            std::make_unique<H5::DataSet>(file_->createDataSet(name, pred(tag), space, props));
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
  // A copy that meets a full disk crashes inside H5Ocopy: reserve room for what it stores first,
  // and fail cleanly when there is none.
  if (const int err = reserve_room(file_->getId(), stored_bytes(from.file_->getId(), name));
      err != 0) {
    h5_redirect_to_memory(file_->getId());
    throw Error(where, write_failure_reason(path_.partial(), err, "HDF5: copying failed"));
  }
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  errno = 0;
  herr_t rc = -1;
  H5E_BEGIN_TRY {
    rc =
        H5Ocopy(from.file_->getId(), name.c_str(), file_->getId(), name.c_str(), H5P_DEFAULT, lcpl);
  }
  H5E_END_TRY;
  const int err = errno;
  H5Pclose(lcpl);
  if (rc < 0) {
    h5_redirect_to_memory(file_->getId());
    throw Error(where,
                write_failure_reason(path_.partial(), err,
                                     "HDF5: copying from " + from.path_.string() + " failed"));
  }
}

void H5Writer::attribute(const std::string& object, const std::string& name,
                         const std::string& value) {
  guarded_write(
      path().string() + ": " + object, path_.partial(), [this] { return file_->getId(); },
      [&] {
        with_object(*file_, object, [&](H5::H5Object& o) { set_string_attr(o, name, value); });
      });
}

void H5Writer::attribute(const std::string& object, const std::string& name, double value) {
  guarded_write(
      path().string() + ": " + object, path_.partial(), [this] { return file_->getId(); },
      [&] {
        with_object(*file_, object, [&](H5::H5Object& o) { set_number_attr(o, name, value); });
      });
}

void H5Writer::commit() {
  const std::string where = path().string();
  const hid_t id = file_->getId();
  const auto fail = [&](int err, const char* what) {
    release_file();
    throw Error(where, write_failure_reason(path_.partial(), err, what));
  };
  if (const int err = h5_prepare_commit(id); err != 0) fail(err, "HDF5: writing failed");
  errno = 0;
  herr_t rc = -1;
  H5E_BEGIN_TRY {
    rc = H5Fflush(id, H5F_SCOPE_GLOBAL);
  }
  H5E_END_TRY;
  if (rc < 0) fail(errno, "HDF5: writing failed");
  errno = 0;
  if (close_quietly(id) < 0) {
    const int err = errno;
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
    file_ = std::make_unique<H5::H5File>(path.string(), H5F_ACC_RDONLY,
                                         H5::FileCreatPropList::DEFAULT, small_cache_access());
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
