#include "engine/h5.h"

#include <algorithm>

namespace swarmex::h5 {
namespace {

template <class T>
hid_t native_type();
template <> hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }
template <> hid_t native_type<float>() { return H5T_NATIVE_FLOAT; }
template <> hid_t native_type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <> hid_t native_type<std::uint64_t>() { return H5T_NATIVE_UINT64; }
template <> hid_t native_type<std::int32_t>() { return H5T_NATIVE_INT32; }
template <> hid_t native_type<std::uint8_t>() { return H5T_NATIVE_UINT8; }

// file types are little-endian, fixed forever
template <class T>
hid_t file_type();
template <> hid_t file_type<double>() { return H5T_IEEE_F64LE; }
template <> hid_t file_type<float>() { return H5T_IEEE_F32LE; }
template <> hid_t file_type<std::int64_t>() { return H5T_STD_I64LE; }
template <> hid_t file_type<std::uint64_t>() { return H5T_STD_U64LE; }
template <> hid_t file_type<std::int32_t>() { return H5T_STD_I32LE; }
template <> hid_t file_type<std::uint8_t>() { return H5T_STD_U8LE; }

Handle string_type() {
  Handle t(H5Tcopy(H5T_C_S1));
  H5Tset_size(t.id(), H5T_VARIABLE);
  H5Tset_cset(t.id(), H5T_CSET_UTF8);
  return t;
}

template <class T>
void scalar_attr(hid_t obj, const std::string& name, const T& v) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  Handle space(H5Screate(H5S_SCALAR));
  Handle a(H5Acreate2(obj, name.c_str(), file_type<T>(), space.id(), H5P_DEFAULT, H5P_DEFAULT));
  if (H5Awrite(a.id(), native_type<T>(), &v) < 0) throw std::runtime_error("HDF5 attribute write");
}

template <class T>
T read_scalar_attr(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) throw std::runtime_error("missing attribute '" + name + "'");
  Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
  T v{};
  if (H5Aread(a.id(), native_type<T>(), &v) < 0) throw std::runtime_error("HDF5 attribute read");
  return v;
}

}  // namespace

void Handle::close() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    case H5I_GENPROP_LST: H5Pclose(id_); break;
    default: break;
  }
  id_ = -1;
}

Handle create_file(const std::string& path) {
  return Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
}

Handle open_file(const std::string& path) {
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw std::runtime_error("cannot open HDF5 file '" + path + "'");
  return Handle(id);
}

Handle create_group(hid_t parent, const std::string& name) {
  return Handle(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
}

Handle open_group(hid_t parent, const std::string& name) {
  const hid_t id = H5Gopen2(parent, name.c_str(), H5P_DEFAULT);
  if (id < 0) throw std::runtime_error("missing group '" + name + "'");
  return Handle(id);
}

bool exists(hid_t parent, const std::string& path) {
  return H5Lexists(parent, path.c_str(), H5P_DEFAULT) > 0;
}

void set_attr(hid_t obj, const std::string& name, double v) { scalar_attr(obj, name, v); }
void set_attr(hid_t obj, const std::string& name, std::int64_t v) { scalar_attr(obj, name, v); }
void set_attr(hid_t obj, const std::string& name, std::uint64_t v) { scalar_attr(obj, name, v); }

void set_attr(hid_t obj, const std::string& name, const std::string& v) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  Handle type = string_type();
  Handle space(H5Screate(H5S_SCALAR));
  Handle a(H5Acreate2(obj, name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT));
  const char* p = v.c_str();
  if (H5Awrite(a.id(), type.id(), &p) < 0) throw std::runtime_error("HDF5 attribute write");
}

bool has_attr(hid_t obj, const std::string& name) { return H5Aexists(obj, name.c_str()) > 0; }

double attr_double(hid_t obj, const std::string& name) { return read_scalar_attr<double>(obj, name); }
std::int64_t attr_int(hid_t obj, const std::string& name) {
  return read_scalar_attr<std::int64_t>(obj, name);
}
std::uint64_t attr_uint(hid_t obj, const std::string& name) {
  return read_scalar_attr<std::uint64_t>(obj, name);
}

std::string attr_string(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) throw std::runtime_error("missing attribute '" + name + "'");
  Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
  Handle type = string_type();
  char* p = nullptr;
  if (H5Aread(a.id(), type.id(), &p) < 0) throw std::runtime_error("HDF5 attribute read");
  std::string out = p ? p : "";
  H5free_memory(p);
  return out;
}

void write_string(hid_t parent, const std::string& name, const std::string& text) {
  Handle type = string_type();
  Handle space(H5Screate(H5S_SCALAR));
  Handle d(H5Dcreate2(parent, name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT,
                      H5P_DEFAULT));
  const char* p = text.c_str();
  if (H5Dwrite(d.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p) < 0) {
    throw std::runtime_error("HDF5 write of '" + name + "'");
  }
}

std::string read_string(hid_t parent, const std::string& name) {
  Handle d(H5Dopen2(parent, name.c_str(), H5P_DEFAULT));
  Handle type = string_type();
  char* p = nullptr;
  if (H5Dread(d.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p) < 0) {
    throw std::runtime_error("HDF5 read of '" + name + "'");
  }
  std::string out = p ? p : "";
  H5free_memory(p);
  return out;
}

template <class T>
void write_array(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
                 const T* data) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total > 0) {
    // chunks of about 64k elements, whole rows where they fit
    std::vector<hsize_t> chunk = dims;
    hsize_t size = total;
    for (std::size_t a = 0; a < chunk.size() && size > 65536; ++a) {
      const hsize_t rest = size / chunk[a];
      chunk[a] = std::max<hsize_t>(1, 65536 / std::max<hsize_t>(1, rest));
      size = chunk[a] * rest;
    }
    H5Pset_chunk(dcpl.id(), static_cast<int>(chunk.size()), chunk.data());
    H5Pset_obj_track_times(dcpl.id(), false);
    H5Pset_shuffle(dcpl.id());
    H5Pset_deflate(dcpl.id(), 4);
  }
  Handle d(H5Dcreate2(parent, name.c_str(), file_type<T>(), space.id(), H5P_DEFAULT, dcpl.id(),
                      H5P_DEFAULT));
  if (total > 0 &&
      H5Dwrite(d.id(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    throw std::runtime_error("HDF5 write of '" + name + "'");
  }
}

template <class T>
std::vector<T> read_array(hid_t parent, const std::string& name, std::vector<hsize_t>* dims) {
  Handle d(H5Dopen2(parent, name.c_str(), H5P_DEFAULT));
  Handle space(H5Dget_space(d.id()));
  const int rank = H5Sget_simple_extent_ndims(space.id());
  std::vector<hsize_t> shape(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.id(), shape.data(), nullptr);
  hsize_t total = 1;
  for (hsize_t s : shape) total *= s;
  std::vector<T> out(total);
  if (total > 0 &&
      H5Dread(d.id(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
    throw std::runtime_error("HDF5 read of '" + name + "'");
  }
  if (dims) *dims = shape;
  return out;
}

template <class T>
Handle create_dataset(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
                      hsize_t chunk_rows, T fill) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  std::vector<hsize_t> chunk = dims;
  chunk[0] = std::max<hsize_t>(1, std::min(chunk_rows, dims[0]));
  for (std::size_t a = 1; a < chunk.size(); ++a) chunk[a] = std::max<hsize_t>(1, chunk[a]);
  H5Pset_chunk(dcpl.id(), static_cast<int>(chunk.size()), chunk.data());
  H5Pset_obj_track_times(dcpl.id(), false);
  H5Pset_shuffle(dcpl.id());
  H5Pset_deflate(dcpl.id(), 4);
  H5Pset_fill_value(dcpl.id(), native_type<T>(), &fill);
  H5Pset_fill_time(dcpl.id(), H5D_FILL_TIME_ALLOC);
  return Handle(H5Dcreate2(parent, name.c_str(), file_type<T>(), space.id(), H5P_DEFAULT,
                           dcpl.id(), H5P_DEFAULT));
}

template <class T>
void write_rows(hid_t dataset, hsize_t first, hsize_t rows, const T* data) {
  Handle space(H5Dget_space(dataset));
  const int rank = H5Sget_simple_extent_ndims(space.id());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = first;
  count[0] = rows;
  H5Sselect_hyperslab(space.id(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  Handle mem(H5Screate_simple(rank, count.data(), nullptr));
  if (H5Dwrite(dataset, native_type<T>(), mem.id(), space.id(), H5P_DEFAULT, data) < 0) {
    throw std::runtime_error("HDF5 row write");
  }
}

Handle open_dataset(hid_t parent, const std::string& name) {
  const hid_t id = H5Dopen2(parent, name.c_str(), H5P_DEFAULT);
  if (id < 0) throw std::runtime_error("missing dataset '" + name + "'");
  return Handle(id);
}

void hard_link(hid_t file, const std::string& target, const std::string& link) {
  if (H5Lcreate_hard(file, target.c_str(), file, link.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0) {
    throw std::runtime_error("HDF5 link " + link);
  }
}

std::vector<std::string> attribute_names(hid_t obj) {
  std::vector<std::string> out;
  H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, nullptr,
              [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
                static_cast<std::vector<std::string>*>(data)->push_back(name);
                return 0;
              },
              &out);
  return out;
}

#define SWARMEX_H5_ARRAY(T)                                                                  \
  template void write_array<T>(hid_t, const std::string&, const std::vector<hsize_t>&,      \
                               const T*);                                                    \
  template std::vector<T> read_array<T>(hid_t, const std::string&, std::vector<hsize_t>*); \
  template Handle create_dataset<T>(hid_t, const std::string&, const std::vector<hsize_t>&,  \
                                    hsize_t, T);                                             \
  template void write_rows<T>(hid_t, hsize_t, hsize_t, const T*);
SWARMEX_H5_ARRAY(double)
SWARMEX_H5_ARRAY(float)
SWARMEX_H5_ARRAY(std::int64_t)
SWARMEX_H5_ARRAY(std::int32_t)
SWARMEX_H5_ARRAY(std::uint8_t)
SWARMEX_H5_ARRAY(std::uint64_t)
#undef SWARMEX_H5_ARRAY

}  // namespace swarmex::h5
