// Gocator CSV export (LMI's documented layout): sections `Name` ... `End`; Info has one header row
// and one value row; Profile / RawProfile have an attribute header and value row, then a data
// header (Frame, Source, Time, Encoder, Z Encoder, Inputs, Exposure, Y, Axis, <columns>) and data
// rows, one per frame and axis (Z range, X for raw profiles, I intensity).
#include <cmath>
#include <map>
#include <optional>

#include "pipeline/core/error.hpp"
#include "stages/import/readers.hpp"
#include "stages/import/text_table.hpp"

namespace cellmap::import {

namespace {

constexpr double kInvalid = -32768.0;

/// "X Resolution" and "XResolution" alike.
std::string normalized(const std::string& name) {
  std::string out;
  for (const char c : lowerCase(name))
    if (c != ' ' && c != '_') out += c;
  return out;
}

struct Section {
  std::string name;
  std::size_t first = 0, end = 0;  ///< rows of the section's body
  int line = 0;                    ///< line of the section name
};

std::vector<Section> sectionsOf(const TextTable& table) {
  std::vector<Section> sections;
  const auto& rows = table.rows();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TextRow& row = rows[i];
    bool single = true;  // a section name or End: one cell (trailing empty cells allowed)
    for (std::size_t c = 1; c < row.cells.size(); ++c) single = single && row.cells[c].empty();
    if (!single || row.cells[0].empty()) continue;
    if (!sections.empty() && sections.back().end == 0) {
      if (row.cells[0] == "End") sections.back().end = i;
      continue;
    }
    if (row.cells[0] == "End") throw InputError("'End' without a section before it", table.at(row));
    sections.push_back({row.cells[0], i + 1, 0, row.line});
  }
  if (!sections.empty() && sections.back().end == 0)
    throw InputError("section '" + sections.back().name + "' (line " +
                         std::to_string(sections.back().line) + ") has no 'End'",
                     Location{table.file(), {}, {}});
  return sections;
}

/// A header row and a value row as name -> cell index.
std::map<std::string, std::size_t> namesOf(const TextRow& header) {
  std::map<std::string, std::size_t> names;
  for (std::size_t c = 0; c < header.cells.size(); ++c)
    names.emplace(normalized(header.cells[c]), c);
  return names;
}

std::size_t requireColumn(const std::map<std::string, std::size_t>& names, const std::string& name,
                          const TextTable& table, const TextRow& header,
                          const std::string& section) {
  const auto it = names.find(normalized(name));
  if (it == names.end())
    throw InputError("the " + section + " header has no column '" + name + "'", table.at(header));
  return it->second;
}

/// A value cell: nullopt for an invalid point (empty or -32768).
std::optional<double> valueCell(const TextTable& table, const TextRow& row, std::size_t c) {
  if (c >= row.cells.size()) table.failCell(row, c, "a value");
  if (row.cells[c].empty()) return std::nullopt;
  const double v = table.number(row, c);
  if (v == kInvalid) return std::nullopt;
  return v;
}

}  // namespace

VendorPass readGocatorCsv(const std::filesystem::path& file, const GocatorOptions& options) {
  const TextTable table(file, Separator::Comma, false);
  const auto& rows = table.rows();
  const std::vector<Section> sections = sectionsOf(table);
  const Location at_file{table.file(), {}, {}};

  // Which profile section.
  const Section* chosen = nullptr;
  const Section* info = nullptr;
  for (const auto& s : sections) {
    if (s.name == "Info") info = &s;
    const bool wanted = options.section.empty() ? (s.name == "Profile" || s.name == "RawProfile")
                                                : s.name == options.section;
    if (!wanted) continue;
    if (chosen)
      throw InputError("the file has both a '" + chosen->name + "' and a '" + s.name +
                           "' section; choose one (--section Profile or RawProfile)",
                       at_file);
    chosen = &s;
  }
  if (!chosen)
    throw InputError(options.section.empty()
                         ? "expected a 'Profile' or 'RawProfile' section (Gocator CSV export)"
                         : "the file has no '" + options.section + "' section",
                     at_file);
  const bool raw = chosen->name == "RawProfile";
  const std::string section = chosen->name;

  // Info: the resolutions (needed for counts).
  double x_res = 0.0, z_res = 0.0;
  if (options.counts) {
    if (!info || info->end < info->first + 2)
      throw InputError("values in counts need the 'Info' section (XResolution, ZResolution)",
                       at_file);
    const TextRow& header = rows[info->first];
    const TextRow& values = rows[info->first + 1];
    const auto names = namesOf(header);
    x_res = table.number(values, requireColumn(names, "XResolution", table, header, "Info"),
                         "XResolution");
    z_res = table.number(values, requireColumn(names, "ZResolution", table, header, "Info"),
                         "ZResolution");
    if (!(x_res > 0) || !(z_res > 0))
      throw InputError("XResolution and ZResolution must be > 0", table.at(values));
  }

  // Attributes.
  if (chosen->end < chosen->first + 3)
    throw InputError(
        "section '" + section + "' needs an attribute header, its values and a data header",
        Location{table.file(), chosen->line, {}});
  const TextRow& attr_header = rows[chosen->first];
  const TextRow& attr = rows[chosen->first + 1];
  const auto attr_names = namesOf(attr_header);
  const auto attribute = [&](const char* name) {
    return table.number(attr, requireColumn(attr_names, name, table, attr_header, section), name);
  };
  const double frame_count = attribute("Frame Count");
  const double column_count = attribute("Column Count");
  const double x_offset = attribute("X Offset");
  const double z_offset = attribute("Z Offset");

  // Data header.
  const TextRow& header = rows[chosen->first + 2];
  const auto names = namesOf(header);
  const std::size_t c_frame = requireColumn(names, "Frame", table, header, section);
  const std::size_t c_source = requireColumn(names, "Source", table, header, section);
  const std::size_t c_time = requireColumn(names, "Time", table, header, section);
  const std::size_t c_encoder = requireColumn(names, "Encoder", table, header, section);
  const std::size_t c_y = requireColumn(names, "Y", table, header, section);
  const std::size_t c_axis = requireColumn(names, "Axis", table, header, section);
  const std::size_t first_value = c_axis + 1;
  const std::size_t width = header.cells.size() - first_value;
  if (width == 0 || static_cast<double>(width) != column_count)
    throw InputError("the data header has " + std::to_string(width) +
                         " value columns but Column Count is " +
                         attr.cells[attr_names.at("columncount")],
                     table.at(header));
  std::vector<double> column_x(width, 0.0);
  for (std::size_t c = 0; c < width; ++c) {
    const double v = table.number(header, first_value + c, "x position or index");
    column_x[c] = options.counts ? x_offset + static_cast<double>(c) * x_res : v;
  }

  // Data rows, grouped by frame.
  struct Frame {
    std::int64_t frame;
    const TextRow *z = nullptr, *x = nullptr, *i = nullptr;
  };
  std::vector<Frame> frames;
  for (std::size_t k = chosen->first + 3; k < chosen->end; ++k) {
    const TextRow& row = rows[k];
    if (row.cells.size() != header.cells.size())
      throw InputError("expected " + std::to_string(header.cells.size()) +
                           " cells as in the data header, got " + std::to_string(row.cells.size()),
                       table.at(row));
    if (table.integer(row, c_source, "Source") != options.source) continue;
    const std::int64_t frame = table.integer(row, c_frame, "Frame");
    if (frames.empty() || frames.back().frame != frame) {
      if (!frames.empty() && frame < frames.back().frame)
        throw InputError("frame " + std::to_string(frame) + " follows frame " +
                             std::to_string(frames.back().frame) + "; frames must increase",
                         table.at(row));
      frames.push_back({frame});
    }
    const std::string axis = row.cells[c_axis];
    const TextRow** slot = axis == "Z"          ? &frames.back().z
                           : axis == "X" && raw ? &frames.back().x
                           : axis == "I"        ? &frames.back().i
                                                : nullptr;
    if (!slot) table.failCell(row, c_axis, raw ? "the axis X, Z or I" : "the axis Z or I", "Axis");
    if (*slot)
      throw InputError("frame " + std::to_string(frame) + " has a second '" + axis +
                           "' row (line " + std::to_string((*slot)->line) + " was the first)",
                       table.at(row));
    *slot = &row;
  }
  if (frames.empty())
    throw InputError(
        "section '" + section + "' has no data rows of Source " + std::to_string(options.source),
        Location{table.file(), chosen->line, {}});
  if (static_cast<double>(frames.size()) != frame_count)
    throw InputError("Frame Count is " + attr.cells[attr_names.at("framecount")] + " but " +
                         std::to_string(frames.size()) + " frames of Source " +
                         std::to_string(options.source) + " follow",
                     table.at(attr));

  const bool with_intensity = frames.front().i != nullptr;
  VendorPass pass;
  (void)checkedPointCount(frames.size(), width, options.max_points, at_file);
  pass.resize(frames.size(), width, with_intensity);
  for (std::size_t r = 0; r < frames.size(); ++r) {
    const Frame& f = frames[r];
    const TextRow* any = f.z ? f.z : f.x ? f.x : f.i;
    if (!f.z || (raw && !f.x))
      throw InputError(
          "frame " + std::to_string(f.frame) + " lacks its " + (f.z ? "X" : "Z") + " row",
          table.at(*any));
    if ((f.i != nullptr) != with_intensity)
      throw InputError("frame " + std::to_string(f.frame) +
                           (with_intensity ? " lacks the I row the first frame has"
                                           : " has an I row the first frame lacks"),
                       table.at(*any));
    pass.time_s.push_back(table.number(*f.z, c_time, "Time") * 1e-6);  // stamps are µs
    pass.encoder.push_back(table.integer(*f.z, c_encoder, "Encoder"));
    pass.y_mm.push_back(table.number(*f.z, c_y, "Y"));
    for (std::size_t c = 0; c < width; ++c) {
      const std::size_t i = pass.index(r, c);
      if (f.i) {
        const auto v = valueCell(table, *f.i, first_value + c);
        pass.intensity[i] = v ? static_cast<float>(*v) : 0.0f;
      }
      const auto z = valueCell(table, *f.z, first_value + c);
      std::optional<double> x = column_x[c];
      if (raw) x = valueCell(table, *f.x, first_value + c);
      if (!z || !x) continue;
      pass.z[i] = static_cast<float>(options.counts ? z_offset + *z * z_res : *z);
      pass.x[i] = static_cast<float>(raw && options.counts ? x_offset + *x * x_res : *x);
    }
  }
  pass.sources.push_back(file);
  return pass;
}

}  // namespace cellmap::import
