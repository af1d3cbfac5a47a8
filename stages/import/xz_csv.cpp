// Generic XZ CSV: profile, point, x, z[, intensity][, time][, encoder], one row per point.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>

#include "pipeline/core/error.hpp"
#include "stages/import/readers.hpp"
#include "stages/import/text_table.hpp"

namespace cellmap::import {

namespace {

/// A measurement cell: a finite number, or missing (empty, nan).
std::optional<double> measurement(const TextTable& table, const TextRow& row, std::size_t column,
                                  const std::string& name) {
  if (column >= row.cells.size()) table.failCell(row, column, "a number", name);
  const std::string& cell = row.cells[column];
  const std::string lower = lowerCase(cell);
  if (cell.empty() || lower == "nan" || lower == "-nan") return std::nullopt;
  double v = 0.0;
  if (!parseNumber(cell, v))
    table.failCell(row, column, "a number (or empty/nan for no return)", name);
  return v;
}

}  // namespace

VendorPass readXzCsv(const std::filesystem::path& file, const XzCsvOptions& options) {
  const TextTable table(file, Separator::Detect, false);
  const TextRow& header = table.rows().front();

  // Columns by name.
  std::map<std::string, std::size_t> column;
  for (std::size_t c = 0; c < header.cells.size(); ++c) {
    const std::string name = lowerCase(header.cells[c]);
    if (!column.emplace(name, c).second)
      throw InputError("the header names column '" + name + "' twice", table.at(header));
  }
  for (const char* required : {"profile", "point", "x", "z"})
    if (!column.count(required))
      throw InputError(std::string("the header has no column '") + required +
                           "'; expected 'profile, point, x, z[, intensity][, time][, encoder]'",
                       table.at(header));
  const auto optional = [&](const char* name) -> std::optional<std::size_t> {
    const auto it = column.find(name);
    return it == column.end() ? std::nullopt : std::optional<std::size_t>(it->second);
  };
  const std::size_t c_profile = column["profile"], c_point = column["point"], c_x = column["x"],
                    c_z = column["z"];
  const auto c_intensity = optional("intensity");
  const auto c_time = optional("time");
  const auto c_encoder = optional("encoder");

  // First pass: the profiles and the width.
  struct Cell {
    std::size_t profile_row;
    std::size_t point;
    std::optional<double> x, z;
    float intensity;
  };
  std::vector<Cell> cells;
  std::vector<std::int64_t> profile_numbers;
  std::vector<double> times;
  std::vector<std::int64_t> encoders;
  std::vector<int> first_line;
  std::size_t width = 0;
  for (std::size_t i = 1; i < table.rows().size(); ++i) {
    const TextRow& row = table.rows()[i];
    if (row.cells.size() != header.cells.size())
      throw InputError("expected " + std::to_string(header.cells.size()) +
                           " cells as in the header, got " + std::to_string(row.cells.size()),
                       table.at(row));
    const std::int64_t profile = table.integer(row, c_profile, "profile");
    const std::int64_t point = table.integer(row, c_point, "point");
    if (point < 0) table.failCell(row, c_point, "a point number >= 0", "point");
    // The point number sizes the profile: bounded before anything is made from it.
    if (static_cast<std::uint64_t>(point) >= options.max_points)
      table.failCell(row, c_point,
                     "a point number below --max-points " + std::to_string(options.max_points),
                     "point");
    if (profile_numbers.empty() || profile != profile_numbers.back()) {
      if (std::find(profile_numbers.begin(), profile_numbers.end(), profile) !=
          profile_numbers.end())
        throw InputError("profile " + std::to_string(profile) +
                             " appears again after other profiles; the rows of a profile must "
                             "stay together",
                         table.at(row));
      profile_numbers.push_back(profile);
      first_line.push_back(row.line);
      if (c_time) times.push_back(table.number(row, *c_time, "time"));
      if (c_encoder) encoders.push_back(table.integer(row, *c_encoder, "encoder"));
    } else if (c_time && table.number(row, *c_time, "time") != times.back()) {
      throw InputError("the time of profile " + std::to_string(profile) +
                           " changes within the profile (it was " + std::to_string(times.back()) +
                           " s on line " + std::to_string(first_line.back()) + ")",
                       table.at(row));
    }
    Cell cell{profile_numbers.size() - 1, static_cast<std::size_t>(point),
              measurement(table, row, c_x, "x"), measurement(table, row, c_z, "z"), 0.0f};
    if (c_intensity) {
      const auto v = measurement(table, row, *c_intensity, "intensity");
      cell.intensity = v ? static_cast<float>(*v) : 0.0f;
    }
    width = std::max(width, cell.point + 1);
    cells.push_back(cell);
  }
  if (profile_numbers.empty())
    throw InputError("the file has a header but no point rows", table.at(header));

  VendorPass pass;
  (void)checkedPointCount(profile_numbers.size(), width, options.max_points, table.at(header));
  pass.resize(profile_numbers.size(), width, c_intensity.has_value());
  std::vector<bool> seen(pass.rows * width, false);
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const Cell& c = cells[k];
    const std::size_t i = pass.index(c.profile_row, c.point);
    if (seen[i])
      throw InputError("point " + std::to_string(c.point) + " of profile " +
                           std::to_string(profile_numbers[c.profile_row]) + " appears twice",
                       table.at(table.rows()[k + 1]));
    seen[i] = true;
    if (c.x && c.z) {
      pass.x[i] = static_cast<float>(*c.x * options.to_mm);
      pass.z[i] = static_cast<float>(*c.z * options.to_mm);
      if (!std::isfinite(pass.x[i]) || !std::isfinite(pass.z[i]))
        throw InputError("point " + std::to_string(c.point) + " of profile " +
                             std::to_string(profile_numbers[c.profile_row]) +
                             " is beyond a float's range in mm",
                         table.at(table.rows()[k + 1]));
    }
    if (c_intensity) pass.intensity[i] = c.intensity;
  }
  pass.time_s = times;
  // The encoder of a profile is the one on its first row.
  pass.encoder = c_encoder ? encoders : profile_numbers;
  pass.sources.push_back(file);
  return pass;
}

}  // namespace cellmap::import
