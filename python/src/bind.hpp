// One geometry's Python classes and functions (Dataset_<g>, Model_<g>, Agent_<g>,
// LookAroundEnv_<g>, VecEnv_<g>, load_<g>, scenes_<g>, objects_<g>); lookaround/__init__.py
// picks the class of the data's or the file's geometry. Each geometry is its own translation
// unit (bind_<g>.cpp), so they compile in parallel.
#pragma once

#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <lookaround/agent/agent.hpp>
#include <lookaround/objects/object_dataset.hpp>
#include <lookaround/scenes/scene_dataset.hpp>

#include "holders.hpp"

namespace lookaround::python {

template <ViewgridGeometry G>
std::vector<py::ssize_t> grid_shape() {
  return {G::elevations, G::azimuths, G::channels, G::height, G::width};
}
template <ViewgridGeometry G>
std::vector<py::ssize_t> view_shape() {
  return {G::channels, G::height, G::width};
}

template <class T>
py::array_t<T> new_array(std::vector<py::ssize_t> shape) {
  return py::array_t<T>(std::move(shape));
}

/// An uninitialised C-contiguous array straight from numpy's C API: no shape vectors, no
/// strides computed here (LookAroundEnv.step makes three per call; this halves their cost).
template <class T, int N>
py::array_t<T> fast_array(const Py_intptr_t (&dims)[N]) {
  auto& api = py::detail::npy_api::get();
  PyObject* descr = api.PyArray_DescrFromType_(py::detail::npy_format_descriptor<T>::value);
  PyObject* a = api.PyArray_NewFromDescr_(api.PyArray_Type_, descr, N, dims, nullptr, nullptr, 0,
                                          nullptr);  // steals descr
  if (!a) throw py::error_already_set();
  return py::reinterpret_steal<py::array_t<T>>(a);
}

/// Proprioception (d_elev, d_azim, elevation) from any sequence of three integral numbers.
inline Proprioception proprioception_from(py::handle obj) {
  py::array a = py::array::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != 3)
    throw BadValue("proprioception must be 3 numbers (d_elevation, d_azimuth, elevation)");
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u' && kind != 'f')
    throw BadValue("proprioception has dtype " + dtype_string(a) + ", expected numbers");
  const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  int v[3];
  for (int k = 0; k < 3; ++k) {
    const double x = d.at(k);
    if (!(x == std::floor(x)) || std::abs(x) > 1e6)
      throw BadValue("proprioception holds " + std::to_string(x) + ", not a grid step");
    v[k] = static_cast<int>(x);
  }
  return {v[0], v[1], v[2]};
}

template <ViewgridGeometry G>
py::tuple state_tuple(const typename model::LookAroundModel<G, Actions, float>::State& s) {
  const auto rows = static_cast<py::ssize_t>(s.h.rows()),
             cols = static_cast<py::ssize_t>(s.h.cols());
  auto h = new_array<float>({rows, cols}), c = new_array<float>({rows, cols});
  std::memcpy(h.mutable_data(), s.h.data(), sizeof(float) * static_cast<std::size_t>(s.h.size()));
  std::memcpy(c.mutable_data(), s.c.data(), sizeof(float) * static_cast<std::size_t>(s.c.size()));
  return py::make_tuple(h, c);
}

template <ViewgridGeometry G>
void bind_geometry(py::module_& m, const std::string& g) {
  using DataT = Data<G>;
  using ModelT = ModelHolder<G>;
  using Core = EnvCore<G>;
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

  // ---- environments ----
  const auto seen = [](const Core& core, std::size_t i, bool* out) {
    for (int e = 0; e < G::elevations; ++e)
      for (int a = 0; a < G::azimuths; ++a) *out++ = core.env().visited(i, e, a);
  };
  const auto make_core = [](std::shared_ptr<DataT> data, const std::string& split,
                            std::size_t batch, int glimpses, std::uint64_t seed,
                            std::shared_ptr<ModelT> model, py::object reward, bool memorize) {
    const RewardMode r = reward.is_none() ? (model ? RewardMode::error_reduction : RewardMode::none)
                                          : reward_mode(reward.cast<std::string>());
    return std::make_unique<Core>(std::move(data), split, batch, glimpses, seed, std::move(model),
                                  r, memorize);
  };
  const auto seed_from = [](Core& core, py::object seed) {
    if (!seed.is_none()) core.seed(seed.cast<std::uint64_t>());
  };

  // LookAroundEnv: one camera, Gymnasium's reset / step.
  struct Single {
    std::unique_ptr<Core> core;
  };
  // The keys, made once: each step builds two dicts.
  const py::str k_view("view"), k_pro("proprioception"), k_t("t"), k_viewgrid("viewgrid"),
      k_position("position"), k_start("start"), k_seen("seen"), k_error("error");
  const auto single_obs = [=](py::object self) {
    Single& s = self.cast<Single&>();
    const Core& core = *s.core;
    auto view = fast_array<float>({C, G::height, G::width});
    core.glimpses_into(view.mutable_data());
    auto pro = fast_array<float>({3});
    core.proprioception_into(pro.mutable_data());
    py::dict obs;
    obs[k_view] = std::move(view);
    obs[k_pro] = std::move(pro);
    obs[k_t] = core.env().time() - 1;
    return obs;
  };
  const auto single_info = [=](const Core& core) {
    py::dict info;
    info[k_viewgrid] = core.items()[0];
    const GridPosition p = core.env().position(0), s = core.env().start(0);
    info[k_position] = py::make_tuple(p.elevation, p.azimuth);
    info[k_start] = py::make_tuple(s.elevation, s.azimuth);
    auto mask = fast_array<bool>({G::elevations, G::azimuths});
    seen(core, 0, mask.mutable_data());
    info[k_seen] = std::move(mask);
    if (core.has_model()) info[k_error] = core.errors()[0];
    return info;
  };
  py::class_<Single>(m, ("LookAroundEnv_" + g).c_str(), py::dynamic_attr())
      .def(py::init([make_core](std::shared_ptr<DataT> data, const std::string& split, int glimpses,
                                std::uint64_t seed, std::shared_ptr<ModelT> model,
                                py::object reward, bool memorize) {
             auto s = std::make_unique<Single>();
             s->core = make_core(std::move(data), split, 1, glimpses, seed, std::move(model),
                                 reward, memorize);
             return s;
           }),
           py::arg("data"), py::arg("split") = "train", py::arg("glimpses") = 4,
           py::arg("seed") = 0, py::arg("model") = py::none(), py::arg("reward") = py::none(),
           py::arg("memorize") = false)
      .def(
          "reset",
          [single_obs, single_info, seed_from](py::object self, py::object seed,
                                               py::object options) {
            Core& core = *self.cast<Single&>().core;
            seed_from(core, seed);
            std::vector<std::size_t> items;
            std::vector<GridPosition> starts;
            bool has_item = false, has_start = false;
            if (!options.is_none()) {
              const auto o = options.cast<py::dict>();
              for (auto kv : o) {
                const auto key = kv.first.cast<std::string>();
                if (key == "viewgrid") {
                  items = {kv.second.cast<std::size_t>()};
                  has_item = true;
                } else if (key == "start") {
                  const auto pos = kv.second.cast<std::pair<int, int>>();
                  starts = {{pos.first, pos.second}};
                  has_start = true;
                } else {
                  throw BadValue("reset: unknown option '" + key + "' (viewgrid, start)");
                }
              }
            }
            core.reset(has_item ? &items : nullptr, has_start ? &starts : nullptr);
            return py::make_tuple(single_obs(self), single_info(core));
          },
          py::kw_only(), py::arg("seed") = py::none(), py::arg("options") = py::none())
      .def(
          "step",
          [single_obs, single_info](py::object self, py::handle action) {
            Core& core = *self.cast<Single&>().core;
            if (!PyLong_Check(action.ptr()) && !PyIndex_Check(action.ptr()))
              throw BadValue("action must be an integer in [0, " + std::to_string(Actions::size) +
                             "), got " +
                             py::str(py::type::of(action).attr("__name__")).cast<std::string>());
            const long long a = PyLong_AsLongLong(
                py::reinterpret_steal<py::object>(PyNumber_Index(action.ptr())).ptr());
            if (a == -1 && PyErr_Occurred()) {  // beyond long long
              PyErr_Clear();
              throw BadValue("action outside [0, " + std::to_string(Actions::size) + ")");
            }
            if (a < 0 || a >= Actions::size)
              throw BadValue("action " + std::to_string(a) + " outside [0, " +
                             std::to_string(Actions::size) + ")");
            const int ai = static_cast<int>(a);
            if (core.has_model()) {
              const py::gil_scoped_release release;
              core.step(&ai);
            } else {
              core.step(&ai);
            }
            return py::make_tuple(single_obs(self), static_cast<double>(core.rewards()[0]),
                                  core.finished(), false, single_info(core));
          },
          py::arg("action"))
      .def(
          "prediction",
          [](py::object self) -> py::object {
            const Core& core = *self.cast<Single&>().core;
            const float* p = core.prediction(0);
            if (!p) return py::none();
            auto r = new_array<float>(grid_shape<G>());
            std::memcpy(r.mutable_data(), p, sizeof(float) * G::grid_size);
            return r;
          },
          "the model's last prediction in the agent's frame (azimuth 0 = the start view)")
      .def_property_readonly("glimpses", [](const Single& s) { return s.core->glimpses(); })
      .def_property_readonly("geometry", [g](const Single&) { return g; })
      .def_property_readonly("split_size", [](const Single& s) { return s.core->split_size(); })
      .def_property_readonly("mean", [](const Single& s) { return s.core->mean(); })
      .def("_time_core_steps", [](Single& s, int episodes) {
        // The C++ work one reset + (T - 1) steps wrap, in a C++ loop: the benchmark's baseline.
        Core& core = *s.core;
        std::vector<float> sink(G::view_size + 3);
        double step_seconds = 0;
        Rng rng(7);
        for (int k = 0; k < episodes; ++k) {
          core.reset(nullptr, nullptr);
          for (int t = 1; t < core.glimpses(); ++t) {
            const int a = uniform_int(rng, Actions::size);
            const auto t0 = std::chrono::steady_clock::now();
            core.step(&a);
            core.glimpses_into(sink.data());
            core.proprioception_into(sink.data() + G::view_size);
            step_seconds +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          }
        }
        return step_seconds / (episodes * std::max(1, core.glimpses() - 1));
      });

  // VecEnv: a batch of cameras stepped in one C++ call; finished members reset on the next
  // step (Gymnasium 1.x's default autoreset), their actions then ignored.
  struct Vec {
    std::unique_ptr<Core> core;
    bool copy = true;
    bool autoreset_next = false;
    py::array_t<float> views;  ///< the observation buffer when copy is off
  };
  const auto vec_result = [seen](Vec& v, bool after_reset) {
    const Core& core = *v.core;
    const auto B = static_cast<py::ssize_t>(core.size());
    std::vector<py::ssize_t> shape = view_shape<G>();
    shape.insert(shape.begin(), B);
    py::array_t<float> views;
    if (v.copy) {
      views = new_array<float>(shape);
      core.glimpses_into(views.mutable_data());
    } else {
      if (v.views.size() == 0) v.views = new_array<float>(shape);
      core.glimpses_into(v.views.mutable_data());
      views = v.views;
    }
    auto pro = new_array<float>({B, 3});
    core.proprioception_into(pro.mutable_data());
    auto t = new_array<std::int64_t>({B});
    auto idx = new_array<std::int64_t>({B});
    auto pos = new_array<std::int32_t>({B, 2});
    auto mask = new_array<bool>({B, G::elevations, G::azimuths});
    for (py::ssize_t i = 0; i < B; ++i) {
      const auto k = static_cast<std::size_t>(i);
      t.mutable_data()[i] = core.env().time() - 1;
      idx.mutable_data()[i] = static_cast<std::int64_t>(core.items()[k]);
      const GridPosition p = core.env().position(k);
      pos.mutable_data()[2 * i] = p.elevation;
      pos.mutable_data()[2 * i + 1] = p.azimuth;
      seen(core, k, mask.mutable_data() + i * G::views);
    }
    py::dict obs, info;
    obs["view"] = views;
    obs["proprioception"] = pro;
    obs["t"] = t;
    info["viewgrid"] = idx;
    info["position"] = pos;
    info["seen"] = mask;
    if (core.has_model()) {
      auto err = new_array<float>({B});
      std::memcpy(err.mutable_data(), core.errors().data(), sizeof(float) * core.size());
      info["error"] = err;
    }
    if (after_reset) return py::make_tuple(obs, info);
    auto rew = new_array<double>({B});
    auto term = new_array<bool>({B});
    auto trunc = new_array<bool>({B});
    const bool fresh = core.env().time() == 1;  // an autoreset step: reward 0, not terminated
    for (py::ssize_t i = 0; i < B; ++i) {
      rew.mutable_data()[i] = fresh ? 0.0 : core.rewards()[static_cast<std::size_t>(i)];
      term.mutable_data()[i] = !fresh && core.finished();
      trunc.mutable_data()[i] = false;
    }
    return py::make_tuple(obs, rew, term, trunc, info);
  };
  py::class_<Vec>(m, ("VecEnv_" + g).c_str(), py::dynamic_attr())
      .def(py::init([make_core](std::shared_ptr<DataT> data, std::size_t batch,
                                const std::string& split, int glimpses, std::uint64_t seed,
                                std::shared_ptr<ModelT> model, py::object reward, bool memorize,
                                bool copy) {
             auto v = std::make_unique<Vec>();
             v->core = make_core(std::move(data), split, batch, glimpses, seed, std::move(model),
                                 reward, memorize);
             v->copy = copy;
             return v;
           }),
           py::arg("data"), py::arg("batch") = 64, py::arg("split") = "train",
           py::arg("glimpses") = 4, py::arg("seed") = 0, py::arg("model") = py::none(),
           py::arg("reward") = py::none(), py::arg("memorize") = false, py::arg("copy") = true)
      .def(
          "reset",
          [vec_result, seed_from](Vec& v, py::object seed, py::object options) {
            Core& core = *v.core;
            seed_from(core, seed);
            std::vector<std::size_t> items;
            std::vector<GridPosition> starts;
            bool has_items = false, has_starts = false;
            if (!options.is_none()) {
              for (auto kv : options.cast<py::dict>()) {
                const auto key = kv.first.cast<std::string>();
                if (key == "viewgrids") {
                  items = kv.second.cast<std::vector<std::size_t>>();
                  has_items = true;
                } else if (key == "starts") {
                  for (const auto& p : kv.second.cast<std::vector<std::pair<int, int>>>())
                    starts.push_back({p.first, p.second});
                  has_starts = true;
                } else {
                  throw BadValue("reset: unknown option '" + key + "' (viewgrids, starts)");
                }
              }
            }
            {
              const py::gil_scoped_release release;
              core.reset(has_items ? &items : nullptr, has_starts ? &starts : nullptr);
            }
            v.autoreset_next = false;
            return vec_result(v, true);
          },
          py::kw_only(), py::arg("seed") = py::none(), py::arg("options") = py::none())
      .def(
          "step",
          [vec_result](Vec& v, py::object actions) {
            Core& core = *v.core;
            const py::array a = py::array::ensure(actions);
            if (!a) throw BadValue("actions must be an array of integers");
            const char kind = a.dtype().kind();
            if (kind != 'i' && kind != 'u')
              throw BadValue("actions have dtype " + dtype_string(a) + ", expected integers");
            if (a.ndim() != 1 || a.shape(0) != static_cast<py::ssize_t>(core.size()))
              throw BadValue("actions have shape " + shape_string(a) + ", expected (" +
                             std::to_string(core.size()) + ",)");
            const auto ints =
                py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
            std::vector<int> act(core.size());
            for (std::size_t i = 0; i < act.size(); ++i) {
              const std::int64_t x = ints.data()[i];
              if (x < 0 || x >= Actions::size)
                throw BadValue("action " + std::to_string(x) + " of member " + std::to_string(i) +
                               " outside [0, " + std::to_string(Actions::size) + ")");
              act[i] = static_cast<int>(x);
            }
            {
              const py::gil_scoped_release release;
              if (v.autoreset_next || !core.started())
                core.reset(nullptr, nullptr);
              else
                core.step(act.data());
            }
            v.autoreset_next = core.finished();
            return vec_result(v, false);
          },
          py::arg("actions"))
      .def_property_readonly("num_envs", [](const Vec& v) { return v.core->size(); })
      .def_property_readonly("glimpses", [](const Vec& v) { return v.core->glimpses(); })
      .def_property_readonly("geometry", [g](const Vec&) { return g; })
      .def_property_readonly("split_size", [](const Vec& v) { return v.core->split_size(); })
      .def_property_readonly("mean", [](const Vec& v) { return v.core->mean(); })
      .def("_time_core_steps", [](Vec& v, int iterations) {
        // The C++ loop the benchmark compares with: step the batch and gather its glimpses and
        // proprioception, resetting when the episodes end.
        Core& core = *v.core;
        std::vector<float> views(core.size() * G::view_size), pro(core.size() * 3);
        std::vector<int> act(core.size());
        Rng rng(7);
        core.reset(nullptr, nullptr);
        const auto t0 = std::chrono::steady_clock::now();
        for (int k = 0; k < iterations; ++k) {
          for (int& a : act) a = uniform_int(rng, Actions::size);
          if (core.finished())
            core.reset(nullptr, nullptr);
          else
            core.step(act.data());
          core.glimpses_into(views.data());
          core.proprioception_into(pro.data());
        }
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
               iterations;
      });

  m.attr(("shape_" + g).c_str()) =
      py::make_tuple(G::elevations, G::azimuths, G::channels, G::height, G::width);
}

}  // namespace lookaround::python
