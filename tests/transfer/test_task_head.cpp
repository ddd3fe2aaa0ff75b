// TaskHead and task_loss: finite-difference gradients in double, hand-computed losses, bad input.
#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/transfer/task_head.hpp>
#include <lookaround/transfer/task_loss.hpp>
#include <support/gradcheck.hpp>

using namespace lookaround;
using namespace lookaround::transfer;
using T = nn::Tensor<double>;

TEST_CASE("TaskHead gradients match finite differences") {
  Rng rng(3);
  TaskHead<double> head(6, 5, 3, "head");
  head.reset_parameters(nn::Init::pytorch, rng);
  T x = testing::random_tensor(4, 6, rng);
  const T r = testing::random_tensor(4, 3, rng);
  auto loss = [&] {
    T y;
    head.forward(x, y);
    return testing::weighted_sum(y, r);
  };
  typename TaskHead<double>::Cache cache;
  T y, dx;
  head.forward(x, y, cache);
  for (auto* p : head.parameters()) p->zero_grad();
  head.backward(r, &dx, cache);
  CHECK(testing::gradient_error(x, dx, loss) < 1e-6);
  for (auto* p : head.parameters()) CHECK(testing::gradient_error(p->value, p->grad, loss) < 1e-6);
  CHECK(head.parameters()[0]->name == "head.0.weight");
  CHECK(head.parameters()[3]->name == "head.2.bias");
}

TEST_CASE("Cross entropy of the task loss: a hand-computed case and its gradient") {
  const TaskSpec task{"recognition", "category", TaskKind::classification, 2};
  T logits(1, 2);
  logits << 0.0, std::log(3.0);  // p = (1/4, 3/4)
  const std::vector<float> label{1};
  T d;
  const T loss = task_loss(task, logits, label, &d);
  CHECK(loss(0, 0) == Approx(-std::log(0.75)));
  CHECK(d(0, 0) == Approx(0.25));
  CHECK(d(0, 1) == Approx(-0.25));
  // Large logits do not overflow.
  logits << 1000.0, 0.0;
  CHECK(task_loss(task, logits, std::vector<float>{1})(0, 0) == Approx(1000.0));
}

TEST_CASE("Relative squared error of the task loss: a hand-computed case") {
  const TaskSpec task{"surface_area", "surface_area", TaskKind::regression, 1};
  T y(2, 1);
  y << 0.4, 0.5;
  const std::vector<float> truth{0.5f, 0.25f};
  T d;
  const T loss = task_loss(task, y, truth, &d);
  CHECK(loss(0, 0) == Approx(0.04).epsilon(1e-6));  // ((0.5 - 0.4) / 0.5)^2
  CHECK(loss(1, 0) == Approx(1.0).epsilon(1e-6));   // ((0.25 - 0.5) / 0.25)^2
  // d/dy of the batch mean: -2 (t - y) / t^2 / B.
  CHECK(d(0, 0) == Approx(-2 * 0.1 / 0.25 / 2).epsilon(1e-6));
  CHECK(d(1, 0) == Approx(2 * 0.25 / 0.0625 / 2).epsilon(1e-6));
}

TEST_CASE("Task loss gradients match finite differences for both kinds") {
  Rng rng(5);
  for (const TaskSpec& task : {TaskSpec{"light", "light", TaskKind::classification, 4},
                               TaskSpec{"area", "surface_area", TaskKind::regression, 1}}) {
    T out = testing::random_tensor(5, task.outputs(), rng);
    std::vector<float> y;
    for (int b = 0; b < 5; ++b)
      y.push_back(task.kind == TaskKind::classification ? static_cast<float>(b % 4)
                                                        : 0.2f + 0.15f * static_cast<float>(b));
    T d;
    task_loss(task, out, y, &d);
    auto loss = [&] { return task_loss(task, out, y).mean(); };
    CHECK(testing::gradient_error(out, d, loss) < 1e-6);
  }
}

TEST_CASE("Task loss rejects labels outside the task and wrong shapes") {
  const TaskSpec cls{"light", "light", TaskKind::classification, 4};
  const TaskSpec reg{"area", "surface_area", TaskKind::regression, 1};
  T out = T::Zero(1, 4);
  CHECK_THROWS_WITH(task_loss(cls, out, std::vector<float>{4}), Catch::Contains("not a class"));
  CHECK_THROWS_WITH(task_loss(cls, out, std::vector<float>{1.5f}), Catch::Contains("not a class"));
  CHECK_THROWS_WITH(task_loss(cls, out, std::vector<float>{1, 2}), Catch::Contains("targets for"));
  CHECK_THROWS_WITH(task_loss(reg, out, std::vector<float>{1}), Catch::Contains("columns"));
  T one = T::Zero(1, 1);
  CHECK_THROWS_WITH(task_loss(reg, one, std::vector<float>{0}), Catch::Contains("not positive"));
  CHECK_THROWS_WITH(task_loss(reg, one, std::vector<float>{std::nanf("")}),
                    Catch::Contains("not positive"));
}

TEST_CASE("Task predictions: argmax (first on ties) or the value") {
  const TaskSpec cls{"r", "category", TaskKind::classification, 3};
  T out(2, 3);
  out << 0, 2, 1, 5, 5, 0;
  CHECK(task_predictions(cls, out) == std::vector<float>{1, 0});
  const TaskSpec reg{"a", "surface_area", TaskKind::regression, 1};
  T v(1, 1);
  v << 0.25;
  CHECK(task_predictions(reg, v) == std::vector<float>{0.25f});
}
