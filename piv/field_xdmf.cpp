#include "piv/field_xdmf.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/output_set.hpp"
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
    // The (u, v, 0) vectors, for ParaView's Glyph filter (scalar u and v alone give no arrows).
    x << "  <Attribute Name=\"" << names::kVelocity
      << "\" AttributeType=\"Vector\" Center=\"Node\">\n"
      << "   <DataItem ItemType=\"HyperSlab\" Dimensions=\"" << grid << " 3\" Type=\"HyperSlab\">\n"
      << "    <DataItem Dimensions=\"3 4\" Format=\"XML\">" << k << " 0 0 0 1 1 1 1 1 " << grid
      << " 3</DataItem>\n"
      << "    <DataItem Dimensions=\"" << nt << " " << grid
      << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << f.h5_name << ":/"
      << names::kVelocity << "</DataItem>\n"
      << "   </DataItem>\n  </Attribute>\n";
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
    x << " <Attribute Name=\"mean_" << names::kVelocity
      << "\" AttributeType=\"Vector\" Center=\"Node\">\n"
      << "  <DataItem Dimensions=\"" << grid << " 3\" NumberType=\"Float\" Precision=\"8\" "
      << "Format=\"HDF\">" << f.h5_name << ":/" << names::kMeanGroup << "/" << names::kVelocity
      << "</DataItem>\n </Attribute>\n";
    x << "</Grid>\n";
  }
  x << "</Domain>\n</Xdmf>\n";
  write_file_checked(out.partial(), x.str(), path.string());
  out.commit();
}

}  // namespace gd::piv

namespace gd::piv {

XdmfFieldFile read_field_xdmf(const std::filesystem::path& path,
                              std::vector<std::string>* datasets) {
  std::ifstream in(path);
  if (!in) throw Error(path.string(), "cannot open");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  if (text.find("<Xdmf") == std::string::npos) throw Error(path.string(), "not an XDMF file");
  XdmfFieldFile f;
  std::smatch m;
  const std::regex topo(
      R"re(<Topology TopologyType="2DRectMesh" Dimensions="([0-9]+) ([0-9]+)")re");
  if (!std::regex_search(text, m, topo))
    throw Error(path.string(), "no 2DRectMesh topology (not a piv sidecar)");
  f.ny = std::stoi(m[1]);
  f.nx = std::stoi(m[2]);
  const std::regex item(R"re(Format="HDF">([^<:]+):/([^<]+)</DataItem>)re");
  const std::regex time(R"re(<Time Value="([^"]+)"/>)re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), item); it != std::sregex_iterator();
       ++it) {
    if (f.h5_name.empty()) f.h5_name = (*it)[1];
    const std::string ds = (*it)[2];
    if (datasets && std::find(datasets->begin(), datasets->end(), ds) == datasets->end())
      datasets->push_back(ds);
    if (ds == names::kXmm) f.calibrated = true;
  }
  if (f.h5_name.empty()) throw Error(path.string(), "names no HDF5 dataset");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), time); it != std::sregex_iterator();
       ++it)
    f.times.push_back(std::stod((*it)[1]));
  f.moments = text.find("<Grid Name=\"mean\"") != std::string::npos;
  return f;
}

}  // namespace gd::piv
