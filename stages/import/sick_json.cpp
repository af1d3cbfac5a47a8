// SICK AppEngine height maps ("Object.save" JSON): range image, reflectance, encoder per row.
#include <array>

#include "pipeline/core/error.hpp"
#include "stages/import/json_file.hpp"
#include "stages/import/readers.hpp"

namespace cellmap::import {

namespace {

/// Decodes base64 (RFC 4648, '=' padding, no line breaks expected but whitespace tolerated).
std::vector<std::uint8_t> decodeBase64(const JsonAt& node) {
  static const std::array<int, 256> table = [] {
    std::array<int, 256> t{};
    t.fill(-1);
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(alphabet[i])] = i;
    return t;
  }();
  const std::string text = node.string();
  std::vector<std::uint8_t> out;
  out.reserve(text.size() / 4 * 3);
  unsigned buffer = 0;
  int bits = 0;
  bool padding = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char ch = static_cast<unsigned char>(text[i]);
    if (ch == '=') {
      padding = true;
      continue;
    }
    if (ch == ' ' || ch == '\n' || ch == '\r' || ch == '\t') continue;
    if (padding || table[ch] < 0)
      node.fail("not valid base64: character " + std::to_string(i) + " is '" +
                std::string(1, static_cast<char>(ch)) + "'");
    buffer = (buffer << 6) | static_cast<unsigned>(table[ch]);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((buffer >> bits) & 0xFF));
    }
  }
  return out;
}

/// One `Image` of the list, decoded to one value per pixel.
struct SickImage {
  std::size_t width = 0, height = 0;
  double pixel_x = 0, pixel_y = 0, pixel_z = 0, origin_x = 0, origin_y = 0, origin_z = 0;
  bool zero_is_missing = true;
  std::vector<std::uint16_t> pixels;
};

SickImage readImage(const JsonAt& element, const std::string& expected_type,
                    std::size_t max_points) {
  if (element["class"].string() != "Image") element["class"].fail("expected \"Image\"");
  const JsonAt data = element["data"];
  SickImage image;
  image.pixel_x = data["PixelSize"]["x"].number();
  image.pixel_y = data["PixelSize"]["y"].number();
  image.pixel_z = data["PixelSize"]["z"].number();
  image.origin_x = data["Origin"]["x"].number();
  image.origin_y = data["Origin"]["y"].number();
  image.origin_z = data["Origin"]["z"].number();
  if (data.has("HandleZeroPixels"))
    image.zero_is_missing = data["HandleZeroPixels"].string() == "MissingData";
  const JsonAt d = data["Data"];
  const std::string type = d["ImageType"].string();
  if (type != expected_type)
    d["ImageType"].fail("expected \"" + expected_type + "\", got \"" + type + "\"");
  const long long w = d["Width"].integer(), h = d["Height"].integer();
  if (w <= 0 || h <= 0) d["Width"].fail("expected a positive width and height");
  image.width = static_cast<std::size_t>(w);
  image.height = static_cast<std::size_t>(h);
  const JsonAt px = d["Pixels"];
  // Before anything is sized from them: 2^32 x 2^32 must not wrap to 0.
  std::size_t n = 0;
  try {
    n = checkedPointCount(image.height, image.width, max_points, {});
  } catch (const InputError& e) {
    d["Width"].fail("Width x Height: " + e.message());
  }
  if (px["numOfElems"].integer() != static_cast<long long>(n))
    px["numOfElems"].fail("expected Width * Height = " + std::to_string(n));
  const std::size_t elem = expected_type == "uint16" ? 2 : 1;
  if (px["elemSz"].integer() != static_cast<long long>(elem))
    px["elemSz"].fail("expected " + std::to_string(elem) + " for " + expected_type);
  const std::string endian = px["endian"].string();
  if (elem == 2 && endian != "big" && endian != "little")
    px["endian"].fail("expected \"big\" or \"little\", got \"" + endian + "\"");
  const std::vector<std::uint8_t> bytes = decodeBase64(px["data"]);
  if (bytes.size() != n * elem)
    px["data"].fail("decodes to " + std::to_string(bytes.size()) + " bytes, expected " +
                    std::to_string(n * elem) + " (" + std::to_string(n) + " pixels of " +
                    std::to_string(elem) + ")");
  image.pixels.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (elem == 1)
      image.pixels[i] = bytes[i];
    else if (endian == "big")
      image.pixels[i] = static_cast<std::uint16_t>(bytes[2 * i] << 8 | bytes[2 * i + 1]);
    else
      image.pixels[i] = static_cast<std::uint16_t>(bytes[2 * i + 1] << 8 | bytes[2 * i]);
  }
  return image;
}

/// The `EncoderValue` vector of a SensorData element, or empty if it has none.
std::vector<std::int64_t> readEncoder(const JsonAt& element, std::size_t rows) {
  const JsonAt content = element["data"]["MetaData"]["data"]["Content"];
  for (std::size_t i = 0; i < content.arraySize(); ++i) {
    const JsonAt entry = content[i];
    if (entry["Key"].string() != "EncoderValue") continue;
    const JsonAt values = entry["Value"];
    if (values.arraySize() != rows)
      values.fail("expected one encoder value per row (" + std::to_string(rows) + "), got " +
                  std::to_string(values.arraySize()));
    std::vector<std::int64_t> out;
    for (std::size_t r = 0; r < rows; ++r) out.push_back(values[r].integer());
    return out;
  }
  return {};
}

}  // namespace

VendorPass readSickJson(const std::filesystem::path& file, std::size_t max_points) {
  const nlohmann::json doc = readJsonFile(file);
  const JsonAt root(doc, file.string(), "");
  const std::size_t n = root.arraySize();
  if (n == 0) root.fail("expected a list [Image(uint16 range), Image(uint8), SensorData]");
  const SickImage range = readImage(root[0], "uint16", max_points);

  VendorPass pass;
  std::optional<SickImage> reflectance;
  for (std::size_t i = 1; i < n; ++i) {
    const JsonAt element = root[i];
    const std::string cls = element["class"].string();
    if (cls == "Image" && !reflectance) {
      reflectance = readImage(element, "uint8", max_points);
      if (reflectance->width != range.width || reflectance->height != range.height)
        element["data"]["Data"].fail("the reflectance image's size differs from the range image's");
    } else if (cls == "SensorData" && pass.encoder.empty()) {
      pass.encoder = readEncoder(element, range.height);
    }
  }

  pass.resize(range.height, range.width, reflectance.has_value());
  for (std::size_t r = 0; r < range.height; ++r) {
    for (std::size_t c = 0; c < range.width; ++c) {
      const std::size_t i = pass.index(r, c);
      if (reflectance) pass.intensity[i] = reflectance->pixels[i];
      const std::uint16_t v = range.pixels[i];
      if (v == 0 && range.zero_is_missing) continue;
      pass.x[i] = static_cast<float>(range.origin_x + static_cast<double>(c) * range.pixel_x);
      pass.z[i] = static_cast<float>(range.origin_z + v * range.pixel_z);
    }
    pass.y_mm.push_back(range.origin_y + static_cast<double>(r) * range.pixel_y);
  }
  pass.sources.push_back(file);
  return pass;
}

}  // namespace cellmap::import
