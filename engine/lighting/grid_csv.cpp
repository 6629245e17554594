#include "engine/lighting/grid_csv.h"

#include <fstream>
#include <iomanip>
#include <stdexcept>

namespace rad {

void writeGridCsv(const std::filesystem::path& path, const CalcGrid& grid, const std::vector<double>& lux,
                  const std::vector<double>& df_percent) {
  std::ofstream out(path);
  out << "x,y,z,lux" << (df_percent.empty() ? "" : ",df_percent") << "\n" << std::setprecision(9);
  for (int j = 0; j < grid.nv; ++j)
    for (int i = 0; i < grid.nu; ++i) {
      const size_t at = static_cast<size_t>(j * grid.nu + i);
      if (!grid.inside[at]) continue;
      const Vec3 x = grid.point(i, j);
      out << x.x << ',' << x.y << ',' << x.z << ',' << lux[at];
      if (!df_percent.empty()) out << ',' << df_percent[at];
      out << "\n";
    }
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace rad
