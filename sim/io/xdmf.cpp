#include "sim/io/xdmf.hpp"

#include <sstream>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/error.hpp"
#include "core/output_set.hpp"
#include "sim/io/snapshot.hpp"

namespace gd::sim {

void write_xdmf(const std::filesystem::path& path, const std::string& h5, std::size_t n,
                const std::vector<XdmfSnapshot>& snaps, bool dbl, const GasGrid* gas,
                OutputSet* outputs) {
  AtomicPath out(path, AtomicPath::Kind::File, false, outputs);
  std::ostringstream f;
  const std::string prec = dbl ? "8" : "4";
  const auto item = [&](const std::string& dims, const std::string& type, const std::string& p,
                        const std::string& ds) {
    return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + type + "\" Precision=\"" + p +
           "\" Format=\"HDF\">" + h5 + ":/" + ds + "</DataItem>";
  };
  const std::string N = std::to_string(n);
  f << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& s : snaps) {
    const std::string g = snapshot_group(s.index);
    f << " <Grid Name=\"" << g << "\" GridType=\"Uniform\">\n"
      << "  <Time Value=\"" << s.time << "\"/>\n"
      << "  <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << N << "\"/>\n"
      << "  <Geometry GeometryType=\"XYZ\">" << item(N + " 3", "Float", prec, g + "/x")
      << "</Geometry>\n";
    const auto attr = [&](const char* name, const char* kind, const std::string& dims,
                          const std::string& type, const std::string& p, const std::string& ds) {
      f << "  <Attribute Name=\"" << name << "\" AttributeType=\"" << kind << "\" Center=\"Node\">"
        << item(dims, type, p, ds) << "</Attribute>\n";
    };
    attr("velocity", "Vector", N + " 3", "Float", prec, g + "/v");
    attr("angular_velocity", "Vector", N + " 3", "Float", prec, g + "/omega");
    attr("radius", "Scalar", N, "Float", "8", kParticleRadius);
    attr("mass", "Scalar", N, "Float", "8", kParticleMass);
    attr("type", "Scalar", N, "Int", "4", kParticleType);
    attr("coordination", "Scalar", N, "Int", "4", g + "/coordination");
    attr("normal_force", "Scalar", N, "Float", prec, g + "/fn");
    f << " </Grid>\n";
  }
  f << "</Grid>\n";
  if (gas) {
    const std::string cells =
        std::to_string(gas->nz) + " " + std::to_string(gas->ny) + " " + std::to_string(gas->nx);
    const std::string nodes = std::to_string(gas->nz + 1) + " " + std::to_string(gas->ny + 1) +
                              " " + std::to_string(gas->nx + 1);
    const std::string h = std::to_string(gas->h);
    f << "<Grid Name=\"gas\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& s : snaps) {
      const std::string g = snapshot_group(s.index) + "/gas";
      f << " <Grid Name=\"" << g << "\" GridType=\"Uniform\">\n"
        << "  <Time Value=\"" << s.time << "\"/>\n"
        << "  <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << nodes << "\"/>\n"
        << "  <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
        << "   <DataItem Dimensions=\"3\" NumberType=\"Float\" Format=\"XML\">0 0 0</DataItem>\n"
        << "   <DataItem Dimensions=\"3\" NumberType=\"Float\" Format=\"XML\">" << h << " " << h
        << " " << h << "</DataItem>\n  </Geometry>\n";
      const auto attr = [&](const char* name, const char* kind, const std::string& dims,
                            const std::string& ds) {
        f << "  <Attribute Name=\"" << name << "\" AttributeType=\"" << kind
          << "\" Center=\"Cell\">" << item(dims, "Float", prec, ds) << "</Attribute>\n";
      };
      attr("eps", "Scalar", cells, g + "/eps");
      attr("p", "Scalar", cells, g + "/p");
      attr("superficial_velocity", "Vector", cells + " 3", g + "/superficial_velocity");
      f << " </Grid>\n";
    }
    f << "</Grid>\n";
  }
  f << "</Domain>\n</Xdmf>\n";
  write_file_checked(out.partial(), f.str(), path.string());
  out.commit();
}

}  // namespace gd::sim
