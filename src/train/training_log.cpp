/// @file
/// @brief CSV training log and SVG loss curves.
#include "gears/train/training_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "gears/core/error.hpp"
#include "gears/io/atomic_file.hpp"

namespace gears {

namespace {
constexpr const char* kHeader =
    "epoch,step,lr,train_loss,train_init_mpjpe_mm,train_mpjpe_mm,val_init_mpjpe_mm,val_mpjpe_mm,"
    "windows_per_second,seconds";
}

void write_training_csv(const std::string& path, const std::vector<EpochRecord>& records) {
  std::ostringstream out;
  out << kHeader << "\n";
  char line[512];
  for (const EpochRecord& r : records) {
    std::snprintf(line, sizeof line, "%d,%lld,%.6g,%.8g,%.6g,%.6g,%.6g,%.6g,%.4g,%.4g\n", r.epoch,
                  r.step, r.lr, r.train_loss, 1e3 * r.train_init_mpjpe, 1e3 * r.train_mpjpe,
                  1e3 * r.val_init_mpjpe, 1e3 * r.val_mpjpe, r.windows_per_second, r.seconds);
    out << line;
  }
  write_file_atomic(path, out.str());
}

std::vector<EpochRecord> read_training_csv(const std::string& path) {
  std::ifstream in(path);
  GEARS_CHECK(in.good(), "cannot read the training log ", path);
  std::string line;
  std::getline(in, line);
  GEARS_CHECK(line == kHeader, path, " is not a gears training log (unexpected header)");
  std::vector<EpochRecord> records;
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    EpochRecord r;
    double mm[4];
    const int n = std::sscanf(line.c_str(), "%d,%lld,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &r.epoch,
                              &r.step, &r.lr, &r.train_loss, &mm[0], &mm[1], &mm[2], &mm[3],
                              &r.windows_per_second, &r.seconds);
    GEARS_CHECK(n == 10, path, ": line ", row, " has ", n, " of 10 values");
    r.train_init_mpjpe = mm[0] / 1e3, r.train_mpjpe = mm[1] / 1e3;
    r.val_init_mpjpe = mm[2] / 1e3, r.val_mpjpe = mm[3] / 1e3;
    records.push_back(r);
  }
  return records;
}

namespace {

/// A polyline of (epoch, log10 value) mapped into the plot box.
std::string polyline(const std::vector<EpochRecord>& rs, double (*value)(const EpochRecord&),
                     double x0, double x1, double lo, double hi, double y0, double y1,
                     const char* colour) {
  std::ostringstream s;
  s << "<polyline fill='none' stroke='" << colour << "' stroke-width='2' points='";
  const double e0 = rs.front().epoch, e1 = std::max<double>(rs.back().epoch, e0 + 1);
  for (const EpochRecord& r : rs) {
    const double v = value(r);
    if (!(v > 0)) continue;
    const double x = x0 + (x1 - x0) * (r.epoch - e0) / (e1 - e0);
    const double y = y1 - (y1 - y0) * (std::log10(v) - lo) / std::max(hi - lo, 1e-9);
    s << x << "," << y << " ";
  }
  s << "'/>\n";
  return s.str();
}

}  // namespace

void write_loss_curve_svg(const std::string& path, const std::vector<EpochRecord>& rs) {
  const double W = 640, H = 400, x0 = 60, x1 = W - 20, y0 = 20, y1 = H - 50;
  std::ostringstream svg;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
      << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' "
         "fill='white'/>\n";
  svg << "<rect x='" << x0 << "' y='" << y0 << "' width='" << x1 - x0 << "' height='" << y1 - y0
      << "' fill='none' stroke='#888'/>\n";
  if (!rs.empty()) {
    auto loss = [](const EpochRecord& r) { return r.train_loss; };
    auto val = [](const EpochRecord& r) { return r.val_mpjpe * 1e3; };
    auto train = [](const EpochRecord& r) { return r.train_mpjpe * 1e3; };
    double lo = 1e300, hi = -1e300;
    for (const EpochRecord& r : rs)
      for (double v : {loss(r), val(r), train(r)})
        if (v > 0) lo = std::min(lo, std::log10(v)), hi = std::max(hi, std::log10(v));
    if (lo > hi) lo = 0, hi = 1;
    lo = std::floor(lo), hi = std::ceil(hi);
    for (double d = lo; d <= hi; d += 1) {
      const double y = y1 - (y1 - y0) * (d - lo) / std::max(hi - lo, 1e-9);
      svg << "<text x='4' y='" << y + 4 << "'>1e" << static_cast<int>(d) << "</text>\n";
    }
    svg << polyline(rs, loss, x0, x1, lo, hi, y0, y1, "#1f77b4");
    svg << polyline(rs, train, x0, x1, lo, hi, y0, y1, "#2ca02c");
    svg << polyline(rs, val, x0, x1, lo, hi, y0, y1, "#d62728");
    svg << "<text x='" << x0 << "' y='" << H - 28 << "'>epoch " << rs.front().epoch << "</text>\n";
    svg << "<text x='" << x1 - 60 << "' y='" << H - 28 << "'>epoch " << rs.back().epoch
        << "</text>\n";
  }
  svg << "<text x='" << x0 << "' y='" << H - 8
      << "'><tspan fill='#1f77b4'>train loss</tspan>  <tspan fill='#2ca02c'>train MPJPE "
         "(mm)</tspan>  "
         "<tspan fill='#d62728'>val MPJPE (mm)</tspan></text>\n</svg>\n";
  write_file_atomic(path, svg.str());
}

}  // namespace gears
