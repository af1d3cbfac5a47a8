#pragma once
/// cellmap's own reader of PCD files (the Point Cloud Library's format: a text header, then the
/// points as `ascii`, `binary` or `binary_compressed` data). It reads every PCD that PCL and
/// cellmap write, and refuses, with one message naming the file, the line and the header
/// keyword, every file whose parts disagree: each declared size is checked against the file's
/// bytes with overflow-checked arithmetic before anything is allocated, the compressed block's
/// sizes against the header and the file before LZF sees it, and every ascii value is parsed
/// strictly (a token that is not a number of its field's type is refused with its line).
///
/// The result is the header and the raw values, like PCL's PCLPointCloud2 but without
/// converting binary_compressed data back into point records: a PcdColumn reads one value per
/// point wherever the file kept it. What a value means (NaN as "no return", which fields must
/// exist) is for the caller to say; PcdHeader::scalar() refuses a field with COUNT != 1.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cellmap::io {

/// A field's value type: the header's TYPE letter and SIZE together (I, U: 1, 2, 4, 8 bytes;
/// F: 4, 8; B: 1, PCL's bool).
enum class PcdType : std::uint8_t {
  Bool,
  Int8,
  UInt8,
  Int16,
  UInt16,
  Int32,
  UInt32,
  Int64,
  UInt64,
  Float32,
  Float64,
};

/// Bytes of one value.
[[nodiscard]] std::size_t sizeOf(PcdType type);
/// As the header writes it: "F 4", "U 1".
[[nodiscard]] std::string typeName(PcdType type);

enum class PcdEncoding { Ascii, Binary, BinaryCompressed };

/// One entry of FIELDS with its SIZE, TYPE and COUNT.
struct PcdField {
  std::string name;  ///< "_" is padding (PCL's convention): read, never a column
  PcdType type = PcdType::Float32;
  std::uint32_t count = 1;  ///< values per point
  std::size_t offset = 0;   ///< bytes from the start of a point record (binary, ascii)

  [[nodiscard]] bool padding() const { return name == "_"; }
  /// Bytes of one point's values of this field.
  [[nodiscard]] std::size_t bytes() const { return count * sizeOf(type); }
};

/// A checked PCD header: the fields, the size of the cloud, and where the data lies.
struct PcdHeader {
  std::string file;  ///< the path as given, for messages
  std::string version;
  std::vector<PcdField> fields;  ///< in file order, at least one
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint64_t points = 0;                              ///< width * height
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};  ///< tx ty tz qw qx qy qz
  PcdEncoding encoding = PcdEncoding::Ascii;
  std::size_t point_step = 0;     ///< bytes of one point record: every field's bytes()
  std::uint64_t data_offset = 0;  ///< the first byte after the DATA line
  std::uint64_t file_size = 0;
  std::uint32_t compressed_size = 0;    ///< binary_compressed: the LZF block's bytes
  std::uint32_t uncompressed_size = 0;  ///< binary_compressed: what it decompresses to
  int count_line = 0;                   ///< line of COUNT (of FIELDS without one), for messages
  int data_line = 0;                    ///< line of DATA: ascii points start on the next

  /// The field of that name (never "_"), or nullptr.
  [[nodiscard]] const PcdField* field(std::string_view name) const;
  /// A field that must hold one value per point: nullptr if absent; throws InputError naming
  /// the file, COUNT's line and the field if its COUNT is not 1.
  [[nodiscard]] const PcdField* scalar(std::string_view name) const;
};

/// One value per point of one element of one field, wherever the cloud keeps it (a point
/// record's bytes, or binary_compressed's column of that field).
class PcdColumn {
 public:
  PcdColumn(const std::uint8_t* first, std::size_t stride, PcdType type)
      : first_(first), stride_(stride), type_(type) {}

  [[nodiscard]] PcdType type() const { return type_; }
  /// The value of a point (0 <= point < PcdHeader::points) as a double.
  [[nodiscard]] double operator[](std::size_t point) const;
  /// The value of a point of a Float32 column, as written.
  [[nodiscard]] float float32(std::size_t point) const {
    float v;
    std::memcpy(&v, first_ + point * stride_, sizeof v);
    return v;
  }

 private:
  const std::uint8_t* first_;
  std::size_t stride_;
  PcdType type_;
};

/// A whole PCD file: its header and its values.
class PcdCloud {
 public:
  PcdCloud(PcdHeader header, std::vector<std::uint8_t> data);

  [[nodiscard]] const PcdHeader& header() const { return header_; }
  [[nodiscard]] std::uint64_t size() const { return header_.points; }
  /// The values of element `element` of a field, or nullopt if there is no such field. An
  /// element past the field's COUNT is an invariant violation.
  [[nodiscard]] std::optional<PcdColumn> column(std::string_view name,
                                                std::uint32_t element = 0) const;
  /// The values of a field that must hold one value per point (PcdHeader::scalar()).
  [[nodiscard]] std::optional<PcdColumn> scalar(std::string_view name) const;
  /// The raw values: point records of point_step bytes (ascii, binary), or for
  /// binary_compressed every non-padding field's values of all points, one field after another.
  [[nodiscard]] const std::vector<std::uint8_t>& data() const { return data_; }

 private:
  [[nodiscard]] PcdColumn columnOf(const PcdField& field, std::uint32_t element) const;

  PcdHeader header_;
  std::vector<std::uint8_t> data_;
};

/// Reads and checks a PCD header without reading the points: every keyword, value and size,
/// the declared data against the file's size, and for binary_compressed the block's two sizes.
/// Throws InputError naming the file, the line and the keyword.
[[nodiscard]] PcdHeader readPcdHeader(const std::filesystem::path& file);

/// Reads a whole PCD file. Throws InputError naming the file (and the line or keyword) for
/// anything readPcdHeader() refuses, truncated data, bytes after the data that are not zeros
/// (PCL pads the files it writes with zeros), corrupt compressed data, and ascii lines that are
/// not the header's values.
[[nodiscard]] PcdCloud readPcd(const std::filesystem::path& file);

}  // namespace cellmap::io
