#include "piv/field_xdmf.hpp"

#include <cmath>
#include <sstream>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/csv_writer.hpp"
#include "piv/field_names.hpp"

namespace gd::piv {

std::filesystem::path xdmf_path_for(const std::filesystem::path& h5) {
  return std::filesystem::path(h5).replace_extension(".xdmf");
}

const std::vector<std::string>& xdmf_field_datasets() {
  static const std::vector<std::string> names_ = {
      names::kU,       names::kV,         names::kUmm,        names::kVmm,         names::kSpeed,
      names::kSpeedMm, names::kVorticity, names::kDivergence, names::kShearStrain, names::kSnr,
      names::kPeak,    names::kFlag,      names::kUSigma,     names::kVSigma};
  return names_;
}

const std::vector<std::string>& xdmf_mean_datasets() {
  static const std::vector<std::string> names_ = [] {
    const std::string m = std::string(names::kMeanGroup) + "/";
    const std::string r = std::string(names::kRmsGroup) + "/";
    return std::vector<std::string>{
        m + names::kU,           m + names::kV,       m + names::kUmm,       m + names::kVmm,
        m + names::kSpeed,       m + names::kSpeedMm, m + names::kVorticity, m + names::kDivergence,
        m + names::kShearStrain, m + names::kSamples, m + names::kFlag,      r + names::kU,
        r + names::kV,           r + names::kUmm,     r + names::kVmm};
  }();
  return names_;
}

namespace {

std::string number_type(const std::string& dataset) {
  const bool is_flag = dataset.size() >= 4 && dataset.substr(dataset.size() - 4) == names::kFlag;
  const bool is_count = dataset.find(names::kSamples) != std::string::npos;
  if (is_flag) return "NumberType=\"UChar\" Precision=\"1\"";
  if (is_count) return "NumberType=\"Int\" Precision=\"4\"";
  return "NumberType=\"Float\" Precision=\"8\"";
}

// XDMF names the attribute; '/' would read as a path in ParaView's array list.
std::string attribute_name(std::string dataset) {
  for (auto& c : dataset)
    if (c == '/') c = '_';
  return dataset;
}

}  // namespace

void write_field_xdmf(const std::filesystem::path& path, const XdmfFieldFile& f,
                      OutputSet* outputs) {
  AtomicPath out(path, AtomicPath::Kind::File, false, outputs);
  const std::string nx = std::to_string(f.nx), ny = std::to_string(f.ny);
  const std::string nt = std::to_string(f.times.size());
  const std::string grid = ny + " " + nx;
  std::ostringstream x;
  const auto geometry = [&](const char* indent) {
    const std::string gx = f.calibrated ? names::kXmm : names::kX;
    const std::string gy = f.calibrated ? names::kYmm : names::kY;
    x << indent << "<Topology TopologyType=\"2DRectMesh\" Dimensions=\"" << grid << "\"/>\n"
      << indent << "<Geometry GeometryType=\"VXVY\">\n"
      << indent << " <DataItem Dimensions=\"" << nx
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << f.h5_name << ":/" << gx
      << "</DataItem>\n"
      << indent << " <DataItem Dimensions=\"" << ny
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << f.h5_name << ":/" << gy
      << "</DataItem>\n"
      << indent << "</Geometry>\n";
  };
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"fields\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < f.times.size(); ++k) {
    x << " <Grid Name=\"field_" << k << "\" GridType=\"Uniform\">\n"
      << "  <Time Value=\"" << format_number(f.times[k]) << "\"/>\n";
    geometry("  ");
    for (const auto& ds : xdmf_field_datasets()) {
      // Field k of the (nt, ny, nx) dataset: start k 0 0, stride 1 1 1, count 1 ny nx.
      x << "  <Attribute Name=\"" << ds << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << "   <DataItem ItemType=\"HyperSlab\" Dimensions=\"" << grid << "\" Type=\"HyperSlab\">\n"
        << "    <DataItem Dimensions=\"3 3\" Format=\"XML\">" << k << " 0 0 1 1 1 1 " << grid
        << "</DataItem>\n"
        << "    <DataItem Dimensions=\"" << nt << " " << grid << "\" " << number_type(ds)
        << " Format=\"HDF\">" << f.h5_name << ":/" << ds << "</DataItem>\n"
        << "   </DataItem>\n  </Attribute>\n";
    }
    x << " </Grid>\n";
  }
  x << "</Grid>\n";
  if (f.moments) {
    x << "<Grid Name=\"mean\" GridType=\"Uniform\">\n";
    geometry(" ");
    for (const auto& ds : xdmf_mean_datasets())
      x << " <Attribute Name=\"" << attribute_name(ds)
        << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << "  <DataItem Dimensions=\"" << grid << "\" " << number_type(ds) << " Format=\"HDF\">"
        << f.h5_name << ":/" << ds << "</DataItem>\n </Attribute>\n";
    x << "</Grid>\n";
  }
  x << "</Domain>\n</Xdmf>\n";
  write_file_checked(out.partial(), x.str(), path.string());
  out.commit();
}

}  // namespace gd::piv
