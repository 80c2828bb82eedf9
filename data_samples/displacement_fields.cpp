#include "data_samples/displacement_fields.hpp"

#include <cmath>

#include "core/error.hpp"

namespace gd::samples {

DisplacementField make_field(const FieldSpec& s, cv::Size image) {
  const cv::Point2d c =
      s.centre.x < 0 ? cv::Point2d(image.width / 2.0, image.height / 2.0) : s.centre;
  const cv::Point2d base = s.shift;
  if (s.kind == "uniform") return [base](cv::Point2d) { return base; };
  if (s.kind == "shear") {
    const double g = s.shear;
    return [base, g, c](cv::Point2d p) { return base + cv::Point2d(g * (p.y - c.y), 0.0); };
  }
  if (s.kind == "rotation") {
    const double w = s.omega;
    return [base, w, c](cv::Point2d p) {
      return base + cv::Point2d(-w * (p.y - c.y), w * (p.x - c.x));
    };
  }
  if (s.kind == "vortex") {
    // Lamb–Oseen: u_θ(r) = Γ / (2π r) · (1 − exp(−r² / r_c²)).
    const double gam = s.circulation, rc = s.core_px;
    return [base, gam, rc, c](cv::Point2d p) {
      const cv::Point2d d = p - c;
      const double r2 = d.dot(d);
      if (r2 < 1e-12) return base;
      const double ut_over_r = gam / (2 * M_PI * r2) * (1 - std::exp(-r2 / (rc * rc)));
      return base + cv::Point2d(-ut_over_r * d.y, ut_over_r * d.x);
    };
  }
  throw Error::at_key("", "--field",
                      "unknown field '" + s.kind + "' (uniform, shear, vortex, rotation)");
}

}  // namespace gd::samples
