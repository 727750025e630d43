#pragma once
// A thin RAII layer over the HDF5 C API: just what swarmex files need.

#include <hdf5.h>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace swarmex::h5 {

/// Owns one HDF5 identifier and closes it with the matching H5*close.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {
    if (id_ < 0) throw std::runtime_error("HDF5 call failed");
  }
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      close();
      id_ = o.id_;
      o.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { close(); }
  [[nodiscard]] hid_t id() const { return id_; }
  /// Gives up ownership (the caller closes the identifier).
  [[nodiscard]] hid_t release() {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }
  void close();

 private:
  hid_t id_ = -1;
};

/// Creates (truncating) a file, or opens one read-only.
[[nodiscard]] Handle create_file(const std::string& path);
[[nodiscard]] Handle open_file(const std::string& path);
[[nodiscard]] Handle create_group(hid_t parent, const std::string& name);
[[nodiscard]] Handle open_group(hid_t parent, const std::string& name);
[[nodiscard]] bool exists(hid_t parent, const std::string& path);

// scalar attributes
void set_attr(hid_t obj, const std::string& name, double v);
void set_attr(hid_t obj, const std::string& name, std::int64_t v);
void set_attr(hid_t obj, const std::string& name, std::uint64_t v);
void set_attr(hid_t obj, const std::string& name, const std::string& v);
[[nodiscard]] bool has_attr(hid_t obj, const std::string& name);
[[nodiscard]] double attr_double(hid_t obj, const std::string& name);
[[nodiscard]] std::int64_t attr_int(hid_t obj, const std::string& name);
[[nodiscard]] std::uint64_t attr_uint(hid_t obj, const std::string& name);
[[nodiscard]] std::string attr_string(hid_t obj, const std::string& name);

/// A variable-length UTF-8 string dataset.
void write_string(hid_t parent, const std::string& name, const std::string& text);
[[nodiscard]] std::string read_string(hid_t parent, const std::string& name);

/// A chunked, compressed dataset of `dims` (row-major). T is one of double,
/// float, int64_t, int32_t, uint8_t.
template <class T>
void write_array(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
                 const T* data);
template <class T>
[[nodiscard]] std::vector<T> read_array(hid_t parent, const std::string& name,
                                        std::vector<hsize_t>* dims = nullptr);

/// Creates a chunked, compressed dataset of `dims` whose unwritten elements
/// read as `fill`; chunks hold `chunk_rows` rows (the first dimension).
template <class T>
[[nodiscard]] Handle create_dataset(hid_t parent, const std::string& name,
                                    const std::vector<hsize_t>& dims, hsize_t chunk_rows, T fill);

/// Writes `rows` consecutive rows (along the first dimension) from `first`.
template <class T>
void write_rows(hid_t dataset, hsize_t first, hsize_t rows, const T* data);

/// Opens a dataset of an open file or group.
[[nodiscard]] Handle open_dataset(hid_t parent, const std::string& name);

/// A hard link: `link` names the same object as `target` (both paths from `file`).
void hard_link(hid_t file, const std::string& target, const std::string& link);

/// Names of an object's attributes, alphabetically.
[[nodiscard]] std::vector<std::string> attribute_names(hid_t obj);

}  // namespace swarmex::h5
