// One geometry's data, model and agent classes: Dataset_<g>, load_<g>, from_arrays_<g>,
// scenes_<g>, objects_<g>, Model_<g>, Agent_<g>.
#pragma once

#include "bind_common.hpp"

namespace lookaround::python {

template <ViewgridGeometry G>
void bind_data_model_agent(py::module_& m, const std::string& g) {
  using DataT = Data<G>;
  using ModelT = ModelHolder<G>;
  using AgentT = Agent<G, Actions, float>;
  using Tensor = nn::Tensor<float>;
  constexpr int C = G::channels;

  // ---- data ----
  py::class_<DataT, std::shared_ptr<DataT>>(m, ("Dataset_" + g).c_str(),
                                            "train / val / test splits of uint8 viewgrids")
      .def_property_readonly("geometry", [g](const DataT&) { return g; })
      .def(
          "size", [](const DataT& d, const std::string& split) { return d.d.split(split).size(); },
          py::arg("split") = "train")
      .def(
          "viewgrids",
          [](py::object self, const std::string& split) {
            const auto& s = self.cast<DataT&>().d.split(split);
            std::vector<py::ssize_t> shape = grid_shape<G>();
            shape.insert(shape.begin(), static_cast<py::ssize_t>(s.size()));
            return readonly_view(s.viewgrids.data(), shape, self);
          },
          py::arg("split") = "train",
          "(count, N, M, C, H, W) uint8, a read-only view of the C++ buffer (no copy)")
      .def(
          "labels",
          [](py::object self, const std::string& split) {
            py::dict out;
            for (const auto& [name, values] : self.cast<DataT&>().d.split(split).labels)
              out[py::str(name)] =
                  readonly_view(values.data(), {static_cast<py::ssize_t>(values.size())}, self);
            return out;
          },
          py::arg("split") = "train", "label name -> float32 read-only view, one per viewgrid")
      .def_property_readonly("category_names", [](const DataT& d) { return d.d.category_names; })
      .def_property_readonly(
          "mean", [](const DataT& d) { return d.d.mean(); },
          "per-channel mean of the train split, 0-255 scale")
      .def(
          "save", [](const DataT& d, const std::string& path) { save_dataset<G>(d.d, path); },
          py::arg("path"), ".lkd (native) or .h5")
      .def("__repr__", [g](const DataT& d) {
        return "<lookaround.Dataset " + g + ": " + std::to_string(d.d.train.size()) + " train, " +
               std::to_string(d.d.val.size()) + " val, " + std::to_string(d.d.test.size()) +
               " test>";
      });

  m.def(("load_" + g).c_str(), [](const std::string& path) {
    auto d = std::make_shared<DataT>();
    d->d = load_dataset<G>(path);
    return d;
  });
  m.def(("from_arrays_" + g).c_str(),
        [](py::object train, py::object val, py::object test) {
          auto d = std::make_shared<DataT>();
          const std::vector<py::ssize_t> tail = grid_shape<G>();
          const char* names[3] = {"train", "val", "test"};
          py::object arrays[3] = {train, val, test};
          for (int k = 0; k < 3; ++k) {
            if (arrays[k].is_none()) continue;
            const std::string what = std::string(names[k]) + " viewgrids";
            const py::array a = as_array(arrays[k], what);
            if (a.ndim() != 6) leading(a, tail, 0, what, "(count, N, M, C, H, W)");
            const py::ssize_t n = leading(
                a, tail, 1, what,
                "(count, " + std::to_string(G::elevations) + ", " + std::to_string(G::azimuths) +
                    ", " + std::to_string(G::channels) + ", " + std::to_string(G::height) + ", " +
                    std::to_string(G::width) + ")");
            const auto u = exact<std::uint8_t>(a, what);
            std::vector<std::uint8_t> values(u.data(), u.data() + u.size());
            d->d.split(names[k]).viewgrids =
                ViewgridBatch<G, std::uint8_t>(static_cast<std::size_t>(n), std::move(values));
          }
          return d;
        },
        py::arg("train"), py::arg("val") = py::none(), py::arg("test") = py::none());
  m.def(("scenes_" + g).c_str(),
        [](std::size_t train, std::size_t val, std::size_t test, std::uint64_t seed, int categories,
           double sun_glow) {
          if (!(sun_glow >= 0 && sun_glow <= 1))
            throw BadValue("sun_glow must lie in [0, 1], got " + std::to_string(sun_glow));
          SceneDatasetOptions o;
          o.train = train, o.val = val, o.test = test, o.seed = seed, o.categories = categories;
          o.render.sun_glow = sun_glow;
          auto d = std::make_shared<DataT>();
          py::gil_scoped_release release;
          d->d = make_scene_dataset<G>(o);
          return d;
        },
        py::arg("train"), py::arg("val"), py::arg("test"), py::arg("seed"), py::arg("categories"),
        py::arg("sun_glow"));
  if constexpr (C == 1)
    m.def(("objects_" + g).c_str(),
          [](std::size_t train, std::size_t val, std::size_t test, std::uint64_t seed,
             const std::string& group) {
            if (group != "training" && group != "heldout")
              throw BadValue("group must be 'training' or 'heldout', got '" + group + "'");
            ObjectDatasetOptions o;
            o.train = train, o.val = val, o.test = test, o.seed = seed;
            auto d = std::make_shared<DataT>();
            py::gil_scoped_release release;
            d->d = make_object_dataset<G>(
                group == "training" ? ObjectGroup::training : ObjectGroup::heldout, o);
            return d;
          },
          py::arg("train"), py::arg("val"), py::arg("test"), py::arg("seed"), py::arg("group"));

  // ---- model ----
  py::class_<ModelT, std::shared_ptr<ModelT>>(m, ("Model_" + g).c_str(),
                                              "the completion model (evaluation mode)")
      .def_static(
          "load", [g](const std::string& path) { return load_model<G>(path, g); }, py::arg("path"))
      .def_property_readonly("geometry", [g](const ModelT&) { return g; })
      .def_property_readonly("mean", [](const ModelT& h) { return h.mean; })
      .def_property_readonly("format", [](const ModelT& h) { return h.format; })
      .def_property_readonly("path", [](const ModelT& h) { return h.path; })
      .def_property_readonly("metadata", [](const ModelT& h) { return h.metadata; })
      .def_property_readonly("known_elevation",
                             [](const ModelT& h) { return h.model.options().known_elevation; })
      .def("zero_state",
           [](const ModelT& h, int batch) { return state_tuple<G>(h.model.zero_state(batch)); })
      .def(
          "step",
          [](ModelT& h, py::object views, py::object proprio, int t, py::object state,
             bool decode) {
            const std::string vshape = "(batch, " + std::to_string(C) + ", " +
                                       std::to_string(G::height) + ", " + std::to_string(G::width) +
                                       ") or (C, H, W)";
            const py::array va = as_array(views, "views");
            const auto B = leading(va, view_shape<G>(), 1, "views", vshape);
            Tensor v(B, G::view_size);
            if (va.dtype().kind() == 'u') {  // raw bytes: centred with the model's mean
              const auto u = exact<std::uint8_t>(va, "views");
              for (py::ssize_t b = 0; b < B; ++b)
                for (int c = 0; c < C; ++c)
                  for (int k = 0; k < G::pixels; ++k)
                    v(b, c * G::pixels + k) = static_cast<float>(
                        (static_cast<double>(u.data()[b * G::view_size + c * G::pixels + k]) -
                         h.mean[static_cast<std::size_t>(c)]) /
                        255.0);
            } else {
              const auto f = exact<float>(va, "views");
              std::memcpy(v.data(), f.data(), sizeof(float) * static_cast<std::size_t>(v.size()));
            }
            const py::array pa = as_array(proprio, "proprioception");
            const int width = pa.ndim() >= 1 ? static_cast<int>(pa.shape(pa.ndim() - 1)) : 0;
            if (width != 3 && width != 4)
              throw BadValue("proprioception has shape " + shape_string(pa) +
                             ", expected (batch, 3) or (batch, 4)");
            const auto PB = leading(pa, {width}, 1, "proprioception", "(batch, 3) or (batch, 4)");
            if (PB != B)
              throw BadValue("proprioception holds " + std::to_string(PB) + " rows for " +
                             std::to_string(B) + " views");
            const char kind = pa.dtype().kind();
            if (kind != 'f' && kind != 'i' && kind != 'u')
              throw BadValue("proprioception has dtype " + dtype_string(pa) + ", expected numbers");
            const auto p =
                py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(pa);
            Tensor pt = Eigen::Map<const Tensor>(p.data(), B, width);
            if (t < 0) throw BadValue("t must be >= 0, got " + std::to_string(t));
            typename ModelT::Model::State prev = h.model.zero_state(B);
            if (!state.is_none()) {
              const auto st = state.cast<py::tuple>();
              if (st.size() != 2) throw BadValue("state must be (h, c)");
              Tensor* parts[2] = {&prev.h, &prev.c};
              for (int k = 0; k < 2; ++k) {
                const py::array sa = as_array(st[static_cast<std::size_t>(k)], "state");
                if (sa.ndim() != 2 || sa.shape(0) != B || sa.shape(1) != prev.h.cols())
                  throw BadValue("state arrays have shape " + shape_string(sa) + ", expected (" +
                                 std::to_string(B) + ", " + std::to_string(prev.h.cols()) + ")");
                const auto f = exact<float>(sa, "state");
                *parts[k] = Eigen::Map<const Tensor>(f.data(), B, prev.h.cols());
              }
            }
            const bool critic = !h.model.options().critic_full_observation;
            {
              py::gil_scoped_release release;
              const std::lock_guard<std::mutex> lock(h.mutex);
              h.model.step(v, pt, t, prev, h.cache,
                           {.decode = decode, .act = true, .critic = critic, .keep_caches = false});
            }
            py::dict out;
            if (decode) {
              std::vector<py::ssize_t> shape = grid_shape<G>();
              shape.insert(shape.begin(), B);
              auto r = new_array<float>(shape);
              std::memcpy(r.mutable_data(), h.cache.prediction.data(),
                          sizeof(float) * static_cast<std::size_t>(h.cache.prediction.size()));
              out["reconstruction"] = r;
            }
            const Tensor probs = nn::Categorical<float>(h.cache.logits).probs();
            auto pr = new_array<float>({B, Actions::size});
            std::memcpy(pr.mutable_data(), probs.data(), sizeof(float) * probs.size());
            out["probabilities"] = pr;
            auto val = new_array<float>({B});
            for (py::ssize_t b = 0; b < B; ++b)
              val.mutable_at(b) = critic ? h.cache.value(b, 0) : std::nanf("");
            out["value"] = val;
            out["state"] = state_tuple<G>(h.cache.state);
            return out;
          },
          py::arg("views"), py::arg("proprioception"), py::arg("t"), py::arg("state") = py::none(),
          py::arg("decode") = true);

  // ---- agent ----
  py::class_<AgentT>(m, ("Agent_" + g).c_str(), "a trained policy for deployment, batch of one")
      .def(py::init([](const ModelT& h, std::uint64_t seed) {
             return std::make_unique<AgentT>(h.model, h.mean, seed);
           }),
           py::arg("model"), py::arg("seed") = 1)
      .def_static(
          "load",
          [g](const std::string& path, std::uint64_t seed) {
            const auto h = load_model<G>(path, g);
            return std::make_unique<AgentT>(h->model, h->mean, seed);
          },
          py::arg("path"), py::arg("seed") = 1)
      .def("reset", &AgentT::reset)
      .def(
          "act",
          [](AgentT& a, py::object view, py::object proprio, bool greedy) {
            const Proprioception p = proprioception_from(proprio);
            const py::array va = as_array(view, "view");
            leading(va, view_shape<G>(), 0, "view",
                    "(" + std::to_string(C) + ", " + std::to_string(G::height) + ", " +
                        std::to_string(G::width) + ")");
            if (va.dtype().kind() == 'u') {
              const auto u = exact<std::uint8_t>(va, "view");
              py::gil_scoped_release release;
              return a.observe(u.data(), p, greedy);
            }
            const auto f = exact<float>(va, "view");
            const Tensor v = Eigen::Map<const Tensor>(f.data(), 1, G::view_size);
            py::gil_scoped_release release;
            return a.observe_preprocessed(v, p, greedy);
          },
          py::arg("view"), py::arg("proprioception"), py::arg("greedy") = true,
          "one glimpse (uint8 raw, or float32 preprocessed as the env's obs['view']) and the "
          "proprioception (d_elevation, d_azimuth, elevation) -> the next action")
      .def("prediction",
           [](AgentT& a) {
             const Tensor& p = a.prediction();
             auto r = new_array<float>(grid_shape<G>());
             std::memcpy(r.mutable_data(), p.data(),
                         sizeof(float) * static_cast<std::size_t>(p.size()));
             return r;
           })
      .def("probabilities",
           [](const AgentT& a) {
             if (a.glimpses() == 0)
               throw std::runtime_error("probabilities before the first act()");
             const Tensor p = a.probabilities();
             auto r = new_array<float>({Actions::size});
             std::memcpy(r.mutable_data(), p.data(), sizeof(float) * Actions::size);
             return r;
           })
      .def_property_readonly("glimpses", &AgentT::glimpses)
      .def_property_readonly("mean", &AgentT::mean)
      .def_property_readonly("geometry", [g](const AgentT&) { return g; });
}

}  // namespace lookaround::python
