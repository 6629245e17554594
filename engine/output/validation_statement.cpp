#include "engine/output/validation_statement.h"

#include <array>

namespace rad {
namespace {

constexpr std::array kCases = {
    ValidationCase{"5.2", "point sources over a plane", 7, 0.00, "1%"},
    ValidationCase{"5.3", "area source", 5, 0.00, "1%"},
    ValidationCase{"5.4", "flux conservation", 2, 0.00, "1%"},
    ValidationCase{"5.6", "diffuse reflection", 5, 0.00, "1% direct, 2% reflected"},
    ValidationCase{"5.7", "diffuse reflection with an internal obstruction", 5, 0.49, "2%; 0 lx in the shadow"},
    ValidationCase{"5.8", "internal reflected component in a cube, reflectance 0 to 0.95", 6, 0.10,
                   "1% (reflectance 0: below 0.1% of the direct mean)"},
    ValidationCase{"5.9", "sky component through a roof opening", 4, 0.13, "2%"},
    ValidationCase{"5.11", "sky component through a facade opening", 4, 0.53, "2%"},
    ValidationCase{"5.13", "sky component with a horizontal mask", 4, 0.42, "2%"},
    ValidationCase{"5.14", "sky component with a vertical mask", 4, 0.53, "2%"},
};

}  // namespace

std::span<const ValidationCase> validationCases() { return kCases; }

std::string_view validationLeftOut() {
  return "Left out: 5.5 (directional transmittance of clear glass) and the cases with glazed roof or "
         "facade openings, as no material here transmits light; the sky cases use the CIE standard "
         "overcast sky only, the one sky this program has.";
}

}  // namespace rad
