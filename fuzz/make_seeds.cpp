// Writes the fuzz targets' seed corpora (fuzz/corpus/<target>/) with the library's own writers,
// and the inputs of past findings (fuzz/regressions/<target>/, run first by scripts/fuzz.sh):
//   lookaround_fuzz_seeds <fuzz folder>
// Committed; re-run when a format changes. A new target adds one block here.
#include <lookaround/data/native_format.hpp>
#include <lookaround/evaluation/trajectories.hpp>
#include <lookaround/io/png.hpp>
#include <lookaround/model/checkpoint.hpp>
#include <lookaround/optim/adam.hpp>
#include <lookaround/training/model_state.hpp>

#include <iostream>
#include <random>

#include "fuzz_seeds.hpp"

using namespace lookaround;
namespace fs = std::filesystem;

namespace {
fs::path folder(const fs::path& root, const std::string& target) {
  fs::create_directories(root / target);
  return root / target;
}
void put(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}
void put(const fs::path& path, const std::string& text) {
  put(path, std::vector<std::uint8_t>(text.begin(), text.end()));
}

template <class G>
Dataset<G> small_dataset(std::size_t train, std::size_t test) {
  Dataset<G> d;
  d.category_names = {"beach", "forest"};
  d.train.viewgrids = ViewgridBatch<G, std::uint8_t>(train, std::uint8_t{7});
  d.train.labels["category"] = std::vector<float>(train, 1.0f);
  d.test.viewgrids = ViewgridBatch<G, std::uint8_t>(test, std::uint8_t{200});
  d.test.labels["category"] = std::vector<float>(test, 0.0f);
  d.test.labels["light"] = std::vector<float>(test, 0.5f);
  return d;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: lookaround_fuzz_seeds <fuzz folder>\n";
    return 2;
  }
  const fs::path root = fs::path(argv[1]) / "corpus", found = fs::path(argv[1]) / "regressions";

  // OFF: no writer in the library; the variants read_off documents.
  const fs::path off = folder(root, "fuzz_off");
  put(off / "cube.off",
      "OFF\n8 6 12\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
      "4 0 1 2 3\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 0 3 7 4\n");
  put(off / "glued.off", "OFF3 1 0\n# comment\r\n0 0 0\n1 0 0 255 0 0\n0 1 0\n3 0 1 2 1 2 3\n");
  put(off / "counts_next_line.off",
      "CNOFF\n\n4 2 0\n0 0 0 0 0 1 1 1 1 1\n1 0 0 0 0 1 1 1 1 1\n"
      "0 1 0 0 0 1 1 1 1 1\n0 0 1 0 0 1 1 1 1 1\n3 0 1 2\n3 0 2 3\n");

  // Native datasets: each preset, empty splits and splits with viewgrids and labels.
  const fs::path native = folder(root, "fuzz_native");
  save_native(native / "sun360_empty.lkd", small_dataset<sun360>(0, 0));
  save_native(native / "sun360_one.lkd", small_dataset<sun360>(1, 0));
  save_native(native / "modelnet_one.lkd", small_dataset<modelnet>(0, 1));

  // Checkpoints: two small parameters' state as the trainer writes it (see fuzz_checkpoint).
  using CG = fuzz::CheckpointGeometry;
  const fs::path ckpt = folder(root, "fuzz_checkpoint");
  {
    auto small = fuzz::small_parameters();
    small.w->value.setConstant(0.5f);
    small.w->grad.setConstant(0.1f);
    optim::Adam<float> adam(small.list);
    adam.step();
    Rng rng(3);
    model::Checkpoint<float> ck;
    ck.shape = model::checkpoint_shape<CG, paper_actions, float>();
    training::store_tensors(small.list, ck);
    training::store_optimizer(adam, ck);
    ck.meta["rng"] = training::rng_state(rng);
    ck.meta["mean"] = "127.5";
    model::save_checkpoint(ckpt / "small_state.ckpt", ck);
    ck.tensors.erase("b");
    ck.tensors["empty"] = nn::Tensor<float>(0, 4);
    model::save_checkpoint(ckpt / "missing_b.ckpt", ck);
  }

  // Found by fuzzing: a tensor of 2^63 x 0 (69 bytes; Eigen aborted on the negative size).
  {
    model::Checkpoint<float> ck;
    ck.shape = model::checkpoint_shape<CG, paper_actions, float>();
    ck.tensors["w"] = nn::Tensor<float>(0, 0);
    const fs::path path = folder(found, "fuzz_checkpoint") / "huge_rows.ckpt";
    model::save_checkpoint(path, ck);
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(path) - 16));
    const std::uint64_t rows = std::uint64_t{1} << 63;
    f.write(reinterpret_cast<const char*>(&rows), 8);
  }
  // Found by fuzzing: many label columns (the quadratic duplicate check took seconds).
  {
    Dataset<sun360> wide;
    for (int k = 0; k < 80000; ++k) wide.train.labels[std::to_string(100000 + k)] = {};
    save_native(folder(found, "fuzz_native") / "wide_labels.lkd", wide);
  }

  // One-view cache: two viewgrids' tables for sun360, written for the target's key.
  const fs::path one_view = folder(root, "fuzz_one_view");
  {
    sidekicks::OneViewTables<sun360> t(fuzz::one_view_key.count);
    for (std::size_t i = 0; i < t.view_error.size(); ++i)
      t.view_error[i] = static_cast<float>(i % 97) / 97.0f;
    sidekicks::save_one_view_tables(one_view / "sun360.lkov", t, fuzz::one_view_key);
  }

  // trajectories.json: two methods on the sun360 grid (a wrap in azimuth, a clamp at the top,
  // a return), one on a 1 x 12 ring; write_trajectories's own layout.
  const fs::path trajectories = folder(root, "fuzz_trajectories");
  {
    using evaluation::Trajectory;
    evaluation::TrajectorySet set{4, 8, 1000.0, {}};
    Trajectory a{3,
                 {0, 7},
                 {{0, 1}, {-1, 0}, {1, -1}},
                 {{0, 7}, {0, 0}, {0, 0}, {1, 7}},
                 {9.5, 8.25, 8.25, 7.0}};
    Trajectory b{5,
                 {2, 3},
                 {{1, 2}, {-1, -2}, {0, 1}},
                 {{2, 3}, {3, 5}, {2, 3}, {2, 4}},
                 {11.0, 9.0, 9.0, 8.5}};
    set.methods.push_back({"lookaround", 4, {a, b}});
    set.methods.push_back({"one-view", 1, {Trajectory{3, {0, 7}, {}, {{0, 7}}, {12.0}}}});
    evaluation::write_trajectories(trajectories / "sun360.json", set);
    evaluation::TrajectorySet ring{1, 12, 1000.0, {}};
    ring.methods.push_back(
        {"rnd-actions",
         3,
         {Trajectory{0, {0, 11}, {{0, 2}, {0, -3}}, {{0, 11}, {0, 1}, {0, 10}}, {4.0, 3.0, 2.5}}}});
    evaluation::write_trajectories(trajectories / "ring.json", ring);
  }

  // Images: PNG of every channel count, JPEG colour and gray, and the headers fuzzing found.
  const fs::path image = folder(root, "fuzz_image");
  for (int c = 1; c <= 4; ++c) {
    Image img(5, 3, c);
    for (std::size_t i = 0; i < img.pixels.size(); ++i)
      img.pixels[i] = static_cast<std::uint8_t>(i * 29);
    put(image / ("c" + std::to_string(c) + ".png"), encode_png(img));
    if (c == 1 || c == 3) put(image / ("c" + std::to_string(c) + ".jpg"), encode_jpeg(img, 80));
  }
  put(image / "hdr_header",
      std::string("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 13000 +X 13000\n"));
  put(image / "gif_header", std::string("GIF89a\x00\x53\x00\x29\x00\x00\x00,\x00", 15));

  // Found by fuzzing stb: headers of formats never meant to be read, and a JPEG whose Huffman
  // code counts sum past 256.
  const fs::path bad_image = folder(found, "fuzz_image");
  put(bad_image / "hdr_13000x13000",
      std::string("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 13000 +X 13000\n\n"));
  put(bad_image / "psd_30000x30000",
      std::string("8BPS\0\1\0\0\0\0\0\0\0\3\0\0\x75\x30\0\0\x75\x30\0\x08\0\x03", 26) +
          std::string(14, '\0'));
  put(bad_image / "gif_21248x10496", std::string("GIF89a\x00\x53\x00\x29\x00\x00\x00,\x00", 15));
  {
    std::vector<std::uint8_t> jpeg = encode_jpeg(Image(16, 16, 3, 90), 90);
    for (std::size_t i = 0; i + 1 < jpeg.size(); ++i)
      if (jpeg[i] == 0xff && jpeg[i + 1] == 0xc4) {
        for (std::size_t k = 0; k < 16; ++k) jpeg.at(i + 5 + k) = 17;  // counts sum to 272
        break;
      }
    put(bad_image / "jpeg_dht_272_codes.jpg", jpeg);
  }

  // HDF5: the target reads a description, not a file: a few fixed random descriptions.
  const fs::path hdf5 = folder(root, "fuzz_hdf5");
  std::mt19937 gen(5);
  for (int k = 0; k < 8; ++k) {
    std::vector<std::uint8_t> bytes(64 + 32 * k);
    for (auto& b : bytes) b = static_cast<std::uint8_t>(gen());
    put(hdf5 / ("description_" + std::to_string(k)), bytes);
  }
  std::cout << "seeds written under " << root << ", regressions under " << found << "\n";
  return 0;
}
