// One geometry's environments: LookAroundEnv_<g> (Gymnasium's reset / step) and VecEnv_<g>
// (a batch stepped in one C++ call).
#pragma once

#include "bind_common.hpp"

namespace lookaround::python {

template <ViewgridGeometry G>
void bind_environments(py::module_& m, const std::string& g) {
  using DataT = Data<G>;
  using ModelT = ModelHolder<G>;
  using Core = EnvCore<G>;
  constexpr int C = G::channels;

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
}

}  // namespace lookaround::python
