// HDF5 adapter (LOOKAROUND_WITH_HDF5, link lookaround::hdf5): Datasets in the published layout,
// datasets train / val / test of uint8 (count, N, M, C, H, W), through the HDF5 C API.
#pragma once

#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "lookaround/data/dataset.hpp"
#include "lookaround/data/load_dataset.hpp"

namespace lookaround {

/// File layout (what save_hdf5 writes and load_hdf5 reads):
///   /train, /val, /test   uint8 (count, N, M, C, H, W), as published. A missing split loads as
///                         empty (the published unseen-class files hold only /test).
///   /\<split\>_\<label\>  one 1-D dataset of `count` numbers per label column, e.g.
///                         /train_category, /test_light; read as float32 from any integer or
///                         float type, written as float32.
///   /category_names       optional 1-D dataset of strings (variable or fixed length).
/// Geometry, rank and element type are checked on load; errors are std::runtime_error messages
/// that name the file, the dataset and what was expected and found.
namespace hdf5_format {
inline constexpr const char* splits[3] = {"train", "val", "test"};
/// A dataset may declare at most this many times more bytes than it stores (compression
/// ratio), so a hostile header cannot make the loader allocate gigabytes of fill values.
inline constexpr std::uint64_t max_expansion = 256;
}  // namespace hdf5_format

namespace detail {

// Owns an hid_t and closes it with the right function.
class H5Handle {
 public:
  H5Handle() = default;
  H5Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  H5Handle(H5Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  H5Handle& operator=(H5Handle&& o) noexcept {
    std::swap(id_, o.id_);
    std::swap(close_, o.close_);
    return *this;
  }
  ~H5Handle() {
    if (id_ >= 0 && close_) close_(id_);
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// Silences HDF5's error-stack printing while it lives: failures become exceptions instead.
class H5Quiet {
 public:
  H5Quiet() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~H5Quiet() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  H5Quiet(const H5Quiet&) = delete;
  H5Quiet& operator=(const H5Quiet&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

inline std::string h5_shape(const std::vector<hsize_t>& dims) {
  std::string s = "(";
  for (std::size_t i = 0; i < dims.size(); ++i)
    s += std::to_string(dims[i]) + (i + 1 < dims.size() ? ", " : "");
  return s + ")";
}

inline std::string h5_type_name(hid_t type) {
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t bytes = H5Tget_size(type);
  const std::string bits = std::to_string(8 * bytes);
  if (cls == H5T_INTEGER) return (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + bits;
  if (cls == H5T_FLOAT) return "float" + bits;
  if (cls == H5T_STRING) return "string";
  if (cls == H5T_COMPOUND) return "compound";
  return "non-numeric type";
}

class H5Reader {
 public:
  explicit H5Reader(const std::filesystem::path& path) : name_(path.string()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) fail("cannot open: no such file");
    if (H5Fis_hdf5(name_.c_str()) <= 0) fail("not an HDF5 file");
    file_ = H5Handle(H5Fopen(name_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file_.valid()) fail("cannot open as HDF5");
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("load_hdf5: " + name_ + ": " + what);
  }
  bool has(const std::string& name) const {
    return H5Lexists(file_.get(), name.c_str(), H5P_DEFAULT) > 0;
  }
  H5Handle open(const std::string& name) const {
    H5Handle d(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d.valid()) fail("'" + name + "' is not a dataset");
    return d;
  }
  static std::vector<hsize_t> dims(hid_t dataset) {
    H5Handle space(H5Dget_space(dataset), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::vector<hsize_t> d(static_cast<std::size_t>(std::max(rank, 0)));
    if (rank > 0) H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
    return d;
  }
  // Refuses a dataset that declares far more bytes than it stores (see max_expansion).
  void check_storage(hid_t dataset, const std::string& name, std::uint64_t bytes) const {
    const std::uint64_t stored = H5Dget_storage_size(dataset);
    if (bytes > (1u << 20) && bytes / hdf5_format::max_expansion > stored)
      fail("dataset '" + name + "' declares " + std::to_string(bytes) + " bytes but stores only " +
           std::to_string(stored) + ": corrupt or hostile file");
  }
  const std::string& name() const { return name_; }
  hid_t file() const { return file_.get(); }

 private:
  std::string name_;
  H5Handle file_;
};

}  // namespace detail

/// Reads a Dataset<G> from an HDF5 file in the published layout (see hdf5_format above).
template <ViewgridGeometry G>
Dataset<G> load_hdf5(const std::filesystem::path& path) {
  detail::H5Quiet quiet;
  detail::H5Reader r(path);
  Dataset<G> d;
  const std::vector<hsize_t> expected{0,
                                      static_cast<hsize_t>(G::elevations),
                                      static_cast<hsize_t>(G::azimuths),
                                      static_cast<hsize_t>(G::channels),
                                      static_cast<hsize_t>(G::height),
                                      static_cast<hsize_t>(G::width)};
  bool any = false;
  for (const char* split : hdf5_format::splits) {
    if (!r.has(split)) continue;
    any = true;
    const std::string name = split;
    detail::H5Handle ds = r.open(name);
    const std::vector<hsize_t> dims = detail::H5Reader::dims(ds.get());
    if (dims.size() != 6)
      r.fail("dataset '" + name + "' has rank " + std::to_string(dims.size()) + " " +
             detail::h5_shape(dims) + ", expected rank 6 (count, N, M, C, H, W)");
    detail::H5Handle type(H5Dget_type(ds.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_INTEGER || H5Tget_size(type.get()) != 1 ||
        H5Tget_sign(type.get()) != H5T_SGN_NONE)
      r.fail("dataset '" + name + "' has element type " + detail::h5_type_name(type.get()) +
             ", expected uint8");
    for (std::size_t k = 1; k < 6; ++k)
      if (dims[k] != expected[k]) {
        auto want = expected;
        want[0] = dims[0];
        r.fail("dataset '" + name + "' has shape " + detail::h5_shape(dims) + ", expected " +
               detail::h5_shape(want) + " (count, N, M, C, H, W) for this geometry");
      }
    const std::uint64_t count = dims[0];
    if (count > (std::uint64_t{1} << 40) / G::grid_size)
      r.fail("dataset '" + name + "' claims " + std::to_string(count) + " viewgrids");
    r.check_storage(ds.get(), name, count * G::grid_size);
    std::vector<std::uint8_t> data(static_cast<std::size_t>(count) * G::grid_size);
    if (count > 0 &&
        H5Dread(ds.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
      r.fail("cannot read dataset '" + name + "' (corrupt or truncated file)");
    DatasetSplit<G>& s = d.split(name);
    s.viewgrids = ViewgridBatch<G, std::uint8_t>(static_cast<std::size_t>(count), std::move(data));
  }
  if (!any) r.fail("holds none of the datasets 'train', 'val', 'test'");

  // Label columns: every dataset named <split>_<label>.
  struct Ctx {
    std::vector<std::string> names;
  } ctx;
  H5Literate(
      r.file(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* n, const H5L_info_t*, void* p) -> herr_t {
        static_cast<Ctx*>(p)->names.emplace_back(n);
        return 0;
      },
      &ctx);
  for (const std::string& full : ctx.names)
    for (const char* split : hdf5_format::splits) {
      const std::string prefix = std::string(split) + "_";
      if (full.rfind(prefix, 0) != 0 || full.size() == prefix.size()) continue;
      DatasetSplit<G>& s = d.split(split);
      detail::H5Handle ds = r.open(full);
      const std::vector<hsize_t> dims = detail::H5Reader::dims(ds.get());
      detail::H5Handle type(H5Dget_type(ds.get()), H5Tclose);
      const H5T_class_t cls = H5Tget_class(type.get());
      if (cls != H5T_INTEGER && cls != H5T_FLOAT)
        r.fail("label dataset '" + full + "' has element type " + detail::h5_type_name(type.get()) +
               ", expected numbers");
      if (dims.size() != 1 || dims[0] != s.size())
        r.fail("label dataset '" + full + "' has shape " + detail::h5_shape(dims) + ", expected (" +
               std::to_string(s.size()) + ") (one value per '" + split + "' viewgrid)");
      std::vector<float>& values = s.labels[full.substr(prefix.size())];
      values.resize(s.size());
      if (!values.empty() &&
          H5Dread(ds.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
        r.fail("cannot read label dataset '" + full + "'");
    }

  if (r.has("category_names")) {
    detail::H5Handle ds = r.open("category_names");
    const std::vector<hsize_t> dims = detail::H5Reader::dims(ds.get());
    detail::H5Handle type(H5Dget_type(ds.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING || dims.size() != 1)
      r.fail("dataset 'category_names' has element type " + detail::h5_type_name(type.get()) +
             " and shape " + detail::h5_shape(dims) + ", expected a 1-D dataset of strings");
    if (dims[0] > 1000000) r.fail("dataset 'category_names' claims " + std::to_string(dims[0]));
    const std::size_t n = static_cast<std::size_t>(dims[0]);
    if (H5Tis_variable_str(type.get()) > 0) {
      detail::H5Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mem.get(), H5T_VARIABLE);
      H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
      std::vector<char*> ptrs(n, nullptr);
      if (n > 0 && H5Dread(ds.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0)
        r.fail("cannot read dataset 'category_names'");
      for (char* p : ptrs) d.category_names.emplace_back(p ? p : "");
      detail::H5Handle space(H5Dget_space(ds.get()), H5Sclose);
      if (n > 0) H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, ptrs.data());
    } else {
      const std::size_t len = H5Tget_size(type.get());
      if (len > 65536) r.fail("dataset 'category_names' has strings of " + std::to_string(len));
      r.check_storage(ds.get(), "category_names", std::uint64_t{n} * len);  // up to 64 GiB else
      std::vector<char> buf(n * len);
      if (n > 0 && H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
        r.fail("cannot read dataset 'category_names'");
      for (std::size_t i = 0; i < n; ++i) {
        std::string s(buf.data() + i * len, len);
        s.erase(s.find_last_not_of('\0') + 1);  // fixed-length strings are padded
        d.category_names.push_back(s);
      }
    }
  }
  return d;
}

/// Writes `dataset` to an HDF5 file in the published layout (see hdf5_format above), viewgrids
/// compressed one per chunk with deflate level `compression` (0 = none), through a temporary
/// file renamed into place.
template <ViewgridGeometry G>
void save_hdf5(const std::filesystem::path& path, const Dataset<G>& dataset, int compression = 4) {
  using detail::H5Handle;
  dataset.validate();
  detail::H5Quiet quiet;
  std::filesystem::path tmp = path;
  tmp += ".tmp" + std::to_string(std::random_device{}() & 0xffffff);
  auto fail = [&](const std::string& what) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("save_hdf5: " + path.string() + ": " + what);
  };
  {
    H5Handle file(H5Fcreate(tmp.string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                  H5Fclose);
    if (!file.valid()) fail("cannot create " + tmp.string());
    auto write = [&](const std::string& name, const std::vector<hsize_t>& dims, hid_t file_type,
                     hid_t mem_type, const void* data, bool chunked) {
      H5Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                     H5Sclose);
      H5Handle props(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
      if (chunked && dims[0] > 0 && compression > 0 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
        std::vector<hsize_t> chunk = dims;
        chunk[0] = 1;
        H5Pset_chunk(props.get(), static_cast<int>(chunk.size()), chunk.data());
        H5Pset_deflate(props.get(), static_cast<unsigned>(std::min(compression, 9)));
      }
      H5Handle ds(H5Dcreate2(file.get(), name.c_str(), file_type, space.get(), H5P_DEFAULT,
                             props.get(), H5P_DEFAULT),
                  H5Dclose);
      if (!ds.valid()) fail("cannot create dataset '" + name + "'");
      if (dims[0] > 0 && H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        fail("cannot write dataset '" + name + "'");
    };
    for (const char* split : hdf5_format::splits) {
      const DatasetSplit<G>& s = dataset.split(split);
      const hsize_t n = s.size();
      write(split,
            {n, static_cast<hsize_t>(G::elevations), static_cast<hsize_t>(G::azimuths),
             static_cast<hsize_t>(G::channels), static_cast<hsize_t>(G::height),
             static_cast<hsize_t>(G::width)},
            H5T_STD_U8LE, H5T_NATIVE_UINT8, s.viewgrids.data(), true);
      for (const auto& [label, values] : s.labels)
        write(std::string(split) + "_" + label, {n}, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT,
              values.data(), false);
    }
    if (!dataset.category_names.empty()) {
      H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(type.get(), H5T_VARIABLE);
      H5Tset_cset(type.get(), H5T_CSET_UTF8);
      std::vector<const char*> ptrs;
      for (const auto& n : dataset.category_names) ptrs.push_back(n.c_str());
      write("category_names", {ptrs.size()}, type.get(), type.get(), ptrs.data(), false);
    }
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) fail("cannot flush " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail("cannot rename " + tmp.string() + ": " + ec.message());
}

/// load_dataset (data/load_dataset.hpp) that also reads HDF5: .h5/.hdf5 files through load_hdf5,
/// every other file as a native one. A separate name rather than a macro inside load_dataset, so
/// the core header means the same in every translation unit whether or not HDF5 is linked.
template <ViewgridGeometry G>
Dataset<G> load_dataset_with_hdf5(const std::filesystem::path& path) {
  return is_hdf5_path(path) ? load_hdf5<G>(path) : load_dataset<G>(path);
}

}  // namespace lookaround
