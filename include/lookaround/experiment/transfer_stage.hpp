// The experiment's transfer stage (the paper's Table 1): model A's task heads on the rnd-actions
// trunk, the task-specific `supervised` policies, and every exploration policy's transfer scores,
// printed and written to transfer.json and transfer.md in the run folder; the evaluations spread
// over the experiment's communicator.
#pragma once

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "lookaround/evaluation/results.hpp"
#include "lookaround/experiment/methods.hpp"
#include "lookaround/experiment/run_record.hpp"
#include "lookaround/experiment/settings.hpp"
#include "lookaround/policies/learned_policy.hpp"
#include "lookaround/transfer/supervised_policy.hpp"
#include "lookaround/transfer/transfer_evaluator.hpp"

namespace lookaround::experiment {

/// The tasks a dataset has labels for, in Table 1's order.
template <ViewgridGeometry G>
std::vector<transfer::TaskSpec> transfer_tasks(const Dataset<G>& d) {
  std::vector<transfer::TaskSpec> tasks;
  if (d.train.has_label("category")) {
    int classes = static_cast<int>(d.category_names.size());
    for (const char* s : {"train", "val", "test"})
      if (d.split(s).has_label("category"))
        for (float v : d.split(s).label("category"))
          classes = std::max(classes, 1 + static_cast<int>(v));
    tasks.push_back({"recognition", "category", transfer::TaskKind::classification, classes});
  }
  if (d.train.has_label("light"))
    tasks.push_back({"light", "light", transfer::TaskKind::classification, 4});
  if (d.train.has_label("surface_area"))
    tasks.push_back({"surface_area", "surface_area", transfer::TaskKind::regression, 1});
  return tasks;
}

/// Table 1 as markdown: one row per method, one column per score, "score ± standard error over
/// viewgrids" where the row has "<score>_sem".
inline std::string transfer_markdown(
    const std::vector<std::pair<std::string, std::string>>& columns,
    const std::vector<std::pair<std::string, std::map<std::string, double>>>& rows) {
  std::ostringstream out;
  out << "| method |";
  for (const auto& c : columns) out << ' ' << c.second << " |";
  out << "\n|---|";
  for (std::size_t k = 0; k < columns.size(); ++k) out << "---:|";
  out << '\n';
  for (const auto& [name, scores] : rows) {
    out << "| " << name << " |";
    for (const auto& c : columns) {
      const auto it = scores.find(c.first);
      const auto sem = scores.find(c.first + "_sem");
      out << ' ' << (it == scores.end() ? std::string("-") : evaluation::format_number(it->second))
          << (it != scores.end() && sem != scores.end() && std::isfinite(sem->second)
                  ? " ± " + evaluation::format_number(sem->second)
                  : std::string())
          << " |";
    }
    out << '\n';
  }
  return out.str();
}

/// Runs the transfer stage after the main experiment. `task_data`: labelled viewgrids of the
/// target tasks (train: model A's heads and the supervised policies, val: head selection, test:
/// the table); `mean`: the channel mean the models were trained with. Its rows are the
/// experiment's methods() that enter transfer, plus the supervised policies; `extra` adds
/// learned agents by name after them. Returns the rows.
template <class Ex, ViewgridGeometry G>
std::vector<std::pair<std::string, std::map<std::string, double>>> run_transfer(
    Ex& ex, const Dataset<G>& task_data, const std::array<double, G::channels>& mean,
    const TransferSettings& ts,
    std::vector<std::pair<std::string, typename Ex::Model*>> extra = {}) {
  using M = typename Ex::Model;
  using A = typename M::actions;
  const ExperimentSettings& s = ex.settings();
  const int T = s.episode_length();
  const auto tasks = transfer_tasks(task_data);
  const bool pose = ts.pose.value_or(!task_data.train.has_label("light"));
  if ((tasks.empty() && !pose) || task_data.test.size() == 0) {
    std::fprintf(stderr, "transfer: no labelled tasks or no test viewgrids; skipped\n");
    return {};
  }
  auto say = [&](const char* what, double sec) {
    if (s.train.progress) std::fprintf(stderr, "transfer: %-28s %.0f s\n", what, sec);
  };

  // Model A: heads on the rnd-actions trunk, from random-motion glimpses of the training split.
  // Trained alike on every process (as are the supervised policies below): their episodes draw
  // from one stream, so spreading them would change the heads; the evaluation is the bulk.
  std::vector<std::size_t> head_items;
  for (std::size_t i = 0; i < task_data.train.size() && (!ts.head_items || i < ts.head_items); ++i)
    head_items.push_back(i);
  const DatasetSplit<G> head_train = task_data.train.select(head_items);
  std::optional<transfer::TaskModel<G, A, float, M>> task_model;
  if (!tasks.empty()) {
    task_model.emplace(ex.rnd_actions(), tasks);
    transfer::HeadTrainingOptions ho;
    ho.episode_length = T;
    ho.episodes_per_item = ts.episodes_per_item;
    ho.epochs = ts.head_epochs;
    ho.seed = s.train.seed;
    say("model A heads", timed([&] { task_model->fit(head_train, task_data.val, mean, ho); }));
  }
  transfer::TaskModel<G, A, float, M>* a = task_model ? &*task_model : nullptr;

  // One evaluation: the task columns on the test split, the pose columns on its first viewgrids.
  transfer::TransferOptions to;
  to.episode_length = T;
  to.max_viewgrids = ts.max_test_items;
  to.start_stride = ts.start_stride;
  to.seed = s.train.seed;
  to.communicator = &ex.communicator();  // its batches spread over the processes
  auto po = to;
  po.pose = true;
  po.max_viewgrids = ts.max_pose_items;
  auto scores = [&](M& agent, auto&& policy, int glimpses, bool with_tasks, bool with_pose) {
    std::map<std::string, double> r;
    auto t = to, p = po;
    t.episode_length = p.episode_length = glimpses;
    if (with_tasks && a)
      r = transfer::evaluate_transfer(agent, policy, a, task_data.test, mean, t).scores;
    if (with_pose && pose)
      for (const auto& [k, v] :
           transfer::evaluate_transfer(agent, policy, nullptr, task_data.test, mean, p).scores)
        r[k] = v;
    return r;
  };
  std::vector<std::pair<std::string, std::map<std::string, double>>> rows;
  auto row = [&](const std::string& name, auto&& f) {
    const double sec = timed([&] { rows.emplace_back(name, f()); });
    say(name.c_str(), sec);
  };
  policies::LearnedPolicy greedy;
  greedy.greedy = s.greedy;
  const auto method_row = [&](const auto& m) {
    const int glimpses = m.glimpses ? m.glimpses : T;
    row(m.name, [&] {
      return with_policy(m, [&](auto& p) { return scores(*m.model, p, glimpses, true, true); });
    });
  };
  // Every row of the experiment's table that enters transfer, the supervised row before the
  // first learned one (Table 1's order).
  const auto& methods = ex.methods();
  auto first_learned = methods.begin();
  while (first_learned != methods.end() && first_learned->kind != MethodKind::learned)
    ++first_learned;
  for (auto it = methods.begin(); it != first_learned; ++it)
    if (it->transfer) method_row(*it);

  // supervised: one policy per task, trained with that task's reward; its row takes each
  // column from the policy of that column's task.
  transfer::SupervisedOptions so;
  so.episode_length = T;
  so.batch_size = std::min<int>(ts.supervised_batch, static_cast<int>(head_train.size()));
  so.seed = s.train.seed;
  std::map<std::string, double> sup;
  const double sup_sec = timed([&] {
    for (std::size_t k = 0; k < tasks.size(); ++k) {
      M policy = ex.rnd_actions();
      so.iterations = ts.supervised_iterations;
      transfer::train_supervised_policy<G, A, float>(
          policy, head_train, mean, transfer::task_reward(*a, k, head_train, T), false, so);
      const auto got = scores(policy, greedy, T, true, false);
      for (const std::string& key : {tasks[k].name, tasks[k].name + "_sem"})
        if (got.count(key)) sup[key] = got.at(key);
    }
    if (pose) {
      M policy = ex.rnd_actions();
      so.iterations = ts.pose_supervised_iterations;
      so.batch_size = std::min(so.batch_size, 16);
      transfer::train_supervised_policy<G, A, float>(
          policy, head_train, mean, transfer::pose_reward<G, A, float, M>(), true, so);
      for (const auto& [k, v] : scores(policy, greedy, T, false, true)) sup[k] = v;
    }
  });
  rows.emplace_back("supervised", sup);
  say("supervised (train + test)", sup_sec);
  for (auto it = first_learned; it != methods.end(); ++it)
    if (it->transfer) method_row(*it);
  for (auto& [name, model] : extra)
    if (model) row(name, [&, m = model] { return scores(*m, greedy, T, true, true); });
  // What the viewgrids alone cost pose estimation: the true viewgrid as the reconstruction.
  if (pose) {
    const auto floor = transfer::pose_floor(task_data.test.viewgrids, ts.max_pose_items);
    rows.emplace_back("true viewgrid (pose floor)",
                      std::map<std::string, double>{{"pose_azimuth", floor.azimuth_deg},
                                                    {"pose_elevation", floor.elevation_deg}});
  }

  // Table 1's columns, in its order, for the scores present.
  std::vector<std::pair<std::string, std::string>> columns;
  const std::vector<std::pair<std::string, std::string>> all{
      {"recognition", "Active recogn. accuracy (%) ^"},
      {"pose_azimuth", "Pose AE azim. (deg) v"},
      {"pose_elevation", "Pose AE elev. (deg) v"},
      {"light", "Light source loc. accuracy (%) ^"},
      {"surface_area", "Surface area RMSE x100 v"}};
  for (const auto& c : all)
    for (const auto& r : rows)
      if (r.second.count(c.first)) {
        columns.push_back(c);
        break;
      }
  std::ostringstream md;
  md << "Transfer (" << s.name << ", T = " << T << "): model A = heads on the rnd-actions "
     << "state trained with random motions; each method's policy chooses the glimpses."
     << " Task columns over " << (to.max_viewgrids ? to.max_viewgrids : task_data.test.size())
     << " test viewgrids";
  if (pose)
    md << ", pose over "
       << (po.max_viewgrids ? std::min(po.max_viewgrids, task_data.test.size())
                            : task_data.test.size())
       << " (the agent's own reconstruction, every view as the reference)";
  md << "; "
     << (ts.start_stride == 1 ? std::string("every start view")
                              : "every " + std::to_string(ts.start_stride) +
                                    "th start view, rotating over the viewgrids")
     << ".\n\n"
     << transfer_markdown(columns, rows);
  // Every process holds the same rows (evaluations gathered, training replicated); rank 0 alone
  // prints and writes them.
  if (!ex.communicator().root()) return rows;
  std::cout << '\n' << md.str();
  std::ofstream(s.out / "transfer.md") << md.str();
  std::ofstream json(s.out / "transfer.json");
  json << "{\n";
  for (const auto& [key, value] : version_fields())  // which build made the numbers
    json << "  " << evaluation::json_string(key) << ": " << value << ",\n";
  json << "  \"dataset\": " << evaluation::json_string(s.name) << ",\n  \"glimpses\": " << T
       << ",\n  \"methods\": [\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    json << "    {\"name\": " << evaluation::json_string(rows[k].first) << ", \"scores\": {";
    bool first = true;
    for (const auto& [name, v] : rows[k].second) {
      json << (first ? "" : ", ") << evaluation::json_string(name) << ": "
           << evaluation::json_number(v);
      first = false;
    }
    json << "}}" << (k + 1 < rows.size() ? "," : "") << '\n';
  }
  json << "  ]\n}\n";
  return rows;
}

}  // namespace lookaround::experiment
