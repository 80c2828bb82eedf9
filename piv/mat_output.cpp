#include "piv/mat_output.hpp"

#include <H5Cpp.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/error.hpp"
#include "core/h5_file.hpp"
#include "core/io_error.hpp"
#include "core/output_set.hpp"

namespace gd::piv {

namespace {

void set_class(H5::H5Object& o) {
  // MATLAB writes the class as a fixed-length, NUL-terminated ASCII string on a scalar space.
  const std::string cls = "double";
  H5::StrType type(H5::PredType::C_S1, cls.size());
  type.setStrpad(H5T_STR_NULLTERM);
  H5::Attribute a = o.createAttribute(mat::kClassAttr, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, cls);
}

}  // namespace

std::string mat73_header(const std::string& created) {
  std::string h =
      "MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: " + created + " HDF5 schema 1.00 .";
  h.resize(116, ' ');
  h.append(8, '\0');  // subsystem data offset: none
  h.push_back('\0');  // version 0x0200, little-endian
  h.push_back('\x02');
  h += "IM";
  return h;
}

struct FieldMatOutput::Impl {
  AtomicPath path;
  std::unique_ptr<H5::H5File> file;
  std::vector<double> x, y;
  std::vector<std::unique_ptr<H5::DataSet>> series;  // u, v, snr, pkh, flag
  std::unique_ptr<H5::DataSet> time;                 // t, 1×nt
  unsigned long long rows = 0;

  Impl(const std::filesystem::path& p, OutputSet* set)
      : path(p, AtomicPath::Kind::File, false, set) {}
  // Also when the constructor failed half-way: closed before the AtomicPath removes the partial.
  ~Impl() { discard(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  std::string where() const { return path.final_path().string(); }
  // HDF5's exceptions carry no errno: the file system says why a write failed.
  template <class F>
  void guarded(F&& f) {
    errno = 0;
    try {
      f();
    } catch (const H5::Exception& e) {
      const int err = errno;
      // The file is lost: its last writes go to memory, so closing it cannot fail (h5_file.hpp).
      if (file) h5_redirect_to_memory(file->getId());
      throw Error(where(), write_failure_reason(path.partial(), err, "HDF5: " + e.getDetailMsg()));
    }
  }
  // Closes a file being discarded without letting libhdf5 retry a failed close.
  void discard() noexcept {
    if (!file) return;
    // By id first, quietly; the wrappers then hold ids that are gone and close nothing.
    const bool gone = h5_discard(file->getId());
    series.clear();
    time.reset();
    if (!gone) {
      static_cast<void>(file.release());
      return;
    }
    file.reset();
  }
};

FieldMatOutput::FieldMatOutput(const std::filesystem::path& path, const Provenance& prov,
                               const VectorField& f)
    : impl_(std::make_unique<Impl>(path, prov.outputs.get())) {
  auto& m = *impl_;
  m.x = f.x;
  m.y = f.y;
  H5::Exception::dontPrint();
  const hsize_t nx = f.x.size(), ny = f.y.size();
  m.guarded([&] {
    H5::FileCreatPropList create;
    create.setUserblock(mat::kUserBlock);
    H5::FileAccPropList access;
    access.setFcloseDegree(H5F_CLOSE_STRONG);
    m.file = std::make_unique<H5::H5File>(m.path.partial().string(), H5F_ACC_TRUNC, create, access);
    // x, y as MATPIV's meshgrid matrices: element (row j, column i) of the ny×nx matrix sits at
    // HDF5 [i][j].
    std::vector<double> gx(nx * ny), gy(nx * ny);
    for (hsize_t i = 0; i < nx; ++i)
      for (hsize_t j = 0; j < ny; ++j) {
        gx[i * ny + j] = f.x[i];
        gy[i * ny + j] = f.y[j];
      }
    const hsize_t dims[2] = {nx, ny};
    for (const auto& [name, data] : {std::pair{mat::kX, &gx}, std::pair{mat::kY, &gy}}) {
      H5::DataSet ds =
          m.file->createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, dims));
      ds.write(data->data(), H5::PredType::NATIVE_DOUBLE);
      set_class(ds);
    }
    const hsize_t start[3] = {0, nx, ny}, max[3] = {H5S_UNLIMITED, nx, ny}, chunk[3] = {1, nx, ny};
    for (const char* name : {mat::kU, mat::kV, mat::kSnr, mat::kPeak, mat::kFlag}) {
      H5::DSetCreatPropList props;
      props.setChunk(3, chunk);
      props.setDeflate(4);
      auto ds = std::make_unique<H5::DataSet>(m.file->createDataSet(
          name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(3, start, max), props));
      set_class(*ds);
      m.series.push_back(std::move(ds));
    }
    // t as a 1×nt row vector: HDF5 (nt, 1).
    const hsize_t t0[2] = {0, 1}, tmax[2] = {H5S_UNLIMITED, 1}, tchunk[2] = {1024, 1};
    H5::DSetCreatPropList props;
    props.setChunk(2, tchunk);
    m.time = std::make_unique<H5::DataSet>(m.file->createDataSet(
        mat::kT, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, t0, tmax), props));
    set_class(*m.time);
  });
}

FieldMatOutput::~FieldMatOutput() = default;

void FieldMatOutput::append(const VectorField& f) {
  auto& m = *impl_;
  if (f.x != m.x || f.y != m.y) throw Error(m.where(), "field grid changed");
  const hsize_t nx = m.x.size(), ny = m.y.size();
  std::vector<double> flag(f.size());
  for (std::size_t k = 0; k < f.size(); ++k) flag[k] = static_cast<double>(f.flag[k]);
  const std::vector<double>* src[5] = {&f.u, &f.v, &f.snr, &f.peak, &flag};
  std::vector<double> t(nx * ny);
  m.guarded([&] {
    for (int q = 0; q < 5; ++q) {
      // Transposed: HDF5 [i][j] = MATLAB (j, i), i.e. column-major ny×nx.
      for (hsize_t j = 0; j < ny; ++j)
        for (hsize_t i = 0; i < nx; ++i) t[i * ny + j] = (*src[q])[j * nx + i];
      H5::DataSet& ds = *m.series[q];
      const hsize_t size[3] = {m.rows + 1, nx, ny};
      ds.extend(size);
      H5::DataSpace space = ds.getSpace();
      const hsize_t offset[3] = {m.rows, 0, 0}, count[3] = {1, nx, ny};
      space.selectHyperslab(H5S_SELECT_SET, count, offset);
      ds.write(t.data(), H5::PredType::NATIVE_DOUBLE, H5::DataSpace(3, count), space);
    }
    const double time = f.time_s();
    const hsize_t size[2] = {m.rows + 1, 1}, offset[2] = {m.rows, 0}, count[2] = {1, 1};
    m.time->extend(size);
    H5::DataSpace space = m.time->getSpace();
    space.selectHyperslab(H5S_SELECT_SET, count, offset);
    m.time->write(&time, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, count), space);
  });
  ++m.rows;
}

void FieldMatOutput::write_moments(const FieldMoments& mo) {
  auto& m = *impl_;
  if (mo.mean.x != m.x || mo.mean.y != m.y) throw Error(m.where(), "mean field on another grid");
  const hsize_t nx = m.x.size(), ny = m.y.size();
  const hsize_t dims[2] = {nx, ny};
  std::vector<double> t(nx * ny);
  m.guarded([&] {
    for (const auto& [name, src] :
         {std::pair{mat::kUMean, &mo.mean.u}, std::pair{mat::kVMean, &mo.mean.v},
          std::pair{mat::kURms, &mo.u_rms}, std::pair{mat::kVRms, &mo.v_rms}}) {
      for (hsize_t j = 0; j < ny; ++j)
        for (hsize_t i = 0; i < nx; ++i) t[i * ny + j] = (*src)[j * nx + i];
      H5::DataSet ds =
          m.file->createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, dims));
      ds.write(t.data(), H5::PredType::NATIVE_DOUBLE);
      set_class(ds);
    }
  });
}

void FieldMatOutput::commit() {
  auto& m = *impl_;
  if (m.rows == 0) throw Error(m.where(), "no vector field to write");
  // The datasets are closed by id (quietly; h5_prepare_commit), then their wrappers let go.
  const int prep = h5_prepare_commit(m.file->getId());
  m.series.clear();
  m.time.reset();
  if (prep != 0) {
    m.discard();
    throw Error(m.where(), write_failure_reason(m.path.partial(), prep, "HDF5: writing failed"));
  }
  m.guarded([&] {
    m.file->flush(H5F_SCOPE_GLOBAL);
    m.file->close();
  });
  m.file.reset();
  // The user block is HDF5's to reserve and ours to fill: MATLAB recognises the file by it.
  std::time_t now = std::time(nullptr);
  char created[64];
  std::strftime(created, sizeof created, "%a %b %d %H:%M:%S %Y", std::gmtime(&now));
  std::string block = mat73_header(created);
  block.resize(mat::kUserBlock, '\0');
  const int fd = ::open(m.path.partial().c_str(), O_WRONLY);
  if (fd < 0) throw Error(m.where(), describe_errno(errno));
  const ssize_t w = ::pwrite(fd, block.data(), block.size(), 0);
  const int err = errno;
  if (::close(fd) != 0 || w != static_cast<ssize_t>(block.size()))
    throw Error(m.where(), write_failure_reason(m.path.partial(), w < 0 ? err : 0,
                                                "writing the MAT-file header failed"));
  // Read back: a file HDF5 cannot open must never get the final name.
  hid_t check = -1;
  H5E_BEGIN_TRY {
    check = H5Fopen(m.path.partial().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  }
  H5E_END_TRY;
  if (check < 0) throw Error(m.where(), "the written MAT-file is unreadable");
  H5Fclose(check);
  sync_file_checked(m.path.partial(), m.where());
  m.path.commit();
}

}  // namespace gd::piv
