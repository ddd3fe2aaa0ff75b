// libFuzzer target: the HDF5 adapter's checks (adapters/hdf5.hpp). The input does not become the
// file's bytes (HDF5's own parser is not ours to harden); it describes a file — which datasets,
// of which rank, shape, element type, storage and contents — that the target writes with the
// HDF5 library and then loads.
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <lookaround/adapters/hdf5.hpp>
#include <vector>

#include "fuzz_seeds.hpp"
#include "fuzz_support.hpp"

namespace {
using G = lookaround::fuzz::Hdf5Geometry;

hid_t pick_type(FuzzedDataProvider& in, bool& is_string) {
  is_string = false;
  switch (in.ConsumeIntegralInRange(0, 6)) {
    case 0:
      return H5Tcopy(H5T_NATIVE_UINT8);
    case 1:
      return H5Tcopy(H5T_NATIVE_INT8);
    case 2:
      return H5Tcopy(H5T_NATIVE_UINT16);
    case 3:
      return H5Tcopy(H5T_NATIVE_FLOAT);
    case 4:
      return H5Tcopy(H5T_NATIVE_DOUBLE);
    case 5: {
      is_string = true;
      const hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, H5T_VARIABLE);
      return t;
    }
    default: {
      is_string = true;
      const hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, in.ConsumeIntegralInRange<std::size_t>(1, 70000));
      return t;
    }
  }
}

// One dataset named `name`: shape near `like` (or anything), written or left to fill values.
void add_dataset(FuzzedDataProvider& in, hid_t file, const std::string& name,
                 std::vector<hsize_t> like) {
  if (in.ConsumeBool()) {  // another rank or shape
    like.resize(in.ConsumeIntegralInRange<std::size_t>(0, 7));
    for (auto& d : like) d = in.ConsumeIntegralInRange<hsize_t>(0, 9);
  }
  if (!like.empty() && in.ConsumeBool())  // a huge or odd count
    like[0] = in.ConsumeBool() ? in.ConsumeIntegral<std::uint32_t>()
                               : in.ConsumeIntegralInRange<hsize_t>(0, 5);
  bool is_string = false;
  const hid_t type = pick_type(in, is_string);
  const hid_t space = like.empty()
                          ? H5Screate(H5S_SCALAR)
                          : H5Screate_simple(static_cast<int>(like.size()), like.data(), nullptr);
  hsize_t total = 1;
  for (hsize_t d : like) total = total * (d ? d : 1);
  const std::size_t elem =
      is_string && H5Tis_variable_str(type) > 0 ? sizeof(char*) : H5Tget_size(type);
  const bool write = total * elem <= 65536 && in.ConsumeBool();
  const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
  if (!write && !like.empty()) {  // chunked and unwritten: declares much, stores nothing
    std::vector<hsize_t> chunk(like.size());  // few chunks: reading fill values stays cheap
    for (std::size_t k = 0; k < like.size(); ++k) chunk[k] = std::clamp<hsize_t>(like[k], 1, 64);
    H5Pset_chunk(plist, static_cast<int>(chunk.size()), chunk.data());
    if (in.ConsumeBool()) H5Pset_deflate(plist, 1);
  }
  const hid_t ds = H5Dcreate2(file, name.c_str(), type, space, H5P_DEFAULT, plist, H5P_DEFAULT);
  if (ds >= 0 && write && total > 0) {
    if (is_string && H5Tis_variable_str(type) > 0) {
      std::vector<std::string> text;
      std::vector<const char*> ptrs;
      for (hsize_t i = 0; i < total; ++i) text.push_back(in.ConsumeRandomLengthString(12));
      for (const auto& s : text) ptrs.push_back(s.c_str());
      H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data());
    } else {
      std::vector<std::uint8_t> bytes = in.ConsumeBytes<std::uint8_t>(total * elem);
      bytes.resize(total * elem);
      H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    }
  }
  if (ds >= 0) H5Dclose(ds);
  H5Pclose(plist);
  H5Sclose(space);
  H5Tclose(type);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto path = lookaround::fuzz::scratch_path(".h5");
  // Every file open callocs HDF5's metadata cache (about 1 MB); past its default free-list limits
  // that memory goes back to the system each time, and under ASan each re-allocation is a fresh
  // mmap whose page faults took two thirds of the run. Unlimited lists keep it for the next input.
  static const bool lists = H5set_free_list_limits(-1, -1, -1, -1, -1, -1) >= 0;
  if (!lists) std::abort();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  FuzzedDataProvider in(data, size);
  // Built in memory and written to the file once, at close.
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_core(fapl, 1 << 16, 1);
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (file < 0) std::abort();
  const std::vector<hsize_t> grid{2, G::elevations, G::azimuths, G::channels, G::height, G::width};
  for (const char* split : {"train", "val", "test"}) {
    if (!in.ConsumeBool()) continue;
    add_dataset(in, file, split, grid);
    for (int k = in.ConsumeIntegralInRange(0, 2); k > 0; --k)
      add_dataset(in, file, std::string(split) + "_" + in.ConsumeRandomLengthString(6), {2});
  }
  if (in.ConsumeBool()) add_dataset(in, file, "category_names", {3});
  H5Fclose(file);
  lookaround::fuzz::expect_clean([&] { (void)lookaround::load_hdf5<G>(path); });
  return 0;
}
