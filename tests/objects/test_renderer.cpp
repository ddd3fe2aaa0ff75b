#include <catch2/catch.hpp>
#include <cmath>
#include <lookaround/objects/primitives.hpp>
#include <lookaround/objects/renderer.hpp>

using namespace lookaround;

namespace {
constexpr double pi = 3.14159265358979323846;

std::vector<std::uint8_t> render(const Mesh& m, const Camera& cam, const Light& light, int h, int w,
                                 const RenderOptions& opt) {
  std::vector<std::uint8_t> img(static_cast<std::size_t>(h) * w);
  Renderer(opt).render(m, cam, light, h, w, img.data());
  return img;
}
std::uint8_t at(const std::vector<std::uint8_t>& img, int w, const Eigen::Vector2d& colrow) {
  return img[static_cast<std::size_t>(std::floor(colrow.y())) * w +
             static_cast<std::size_t>(std::floor(colrow.x()))];
}
}  // namespace

TEST_CASE("camera conventions", "[renderer]") {
  const Camera top = Camera::on_sphere(75, 20, 3);
  CHECK(top.position.z() > 2.8);  // elevation +75: above the object
  const Camera side = Camera::on_sphere(0, 90, 3);
  CHECK(side.position.isApprox(Eigen::Vector3d(0, 3, 0), 1e-12));  // azimuth 90: +y (CCW from +x)
  CHECK(side.up.isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
  // Seen from +y, +x is on the left of the image; the world's z points to row 0.
  const Eigen::Vector2d px = side.project({0.5, 0, 0}, 32, 32, 42),
                        pz = side.project({0, 0, 0.5}, 32, 32, 42);
  CHECK(px.x() < 16);
  CHECK(pz.y() < 16);
  CHECK(pz.x() == Approx(16));
  const Camera pole = Camera::on_sphere(90, 0, 3);  // well defined at the pole
  CHECK(pole.right.norm() == Approx(1.0));
  CHECK(std::abs(pole.right.dot(pole.forward)) < 1e-12);
}

TEST_CASE("a sphere's silhouette covers pi r^2 within 2 % at 128x128", "[renderer]") {
  const Mesh sphere = ellipsoid_mesh(Eigen::Vector3f::Zero(), Eigen::Vector3f::Ones(), 64, 128);
  RenderOptions opt;
  opt.ambient = 1.0;  // every covered sample is 1: a pixel's value is its covered fraction
  opt.diffuse = 0.0;
  for (double elevation : {-75.0, 15.0, 45.0}) {
    const auto img =
        render(sphere, Camera::on_sphere(elevation, 56, opt.distance), {}, 128, 128, opt);
    double covered = 0;
    for (auto v : img) covered += v / 255.0;
    // The tangent cone from the camera has half-angle asin(1 / distance); on the image plane at
    // focal length f = 64 / tan(fov / 2) pixels its radius is f tan(asin(1 / d)).
    const double f = 64.0 / std::tan(opt.fov_deg * pi / 360.0);
    const double r = f * std::tan(std::asin(1.0 / opt.distance));
    CHECK(covered == Approx(pi * r * r).epsilon(0.02));
  }
}

TEST_CASE("the face turned towards the light is the brightest", "[renderer]") {
  const Mesh cube = box_mesh(Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(1.0f));
  const RenderOptions opt;
  const Camera cam = Camera::on_sphere(30, 45, opt.distance);  // sees the +x, +y and +z faces
  const Eigen::Vector3d centres[3] = {{0.5, 0, 0}, {0, 0.5, 0}, {0, 0, 0.5}};
  const Light lights[3] = {{0, 0}, {0, 90}, {90, 0}};  // from +x, from +y, from above
  for (int lit = 0; lit < 3; ++lit) {
    const auto img = render(cube, cam, lights[lit], 64, 64, opt);
    int values[3];
    for (int f = 0; f < 3; ++f)
      values[f] = at(img, 64, cam.project(centres[f], 64, 64, opt.fov_deg));
    for (int f = 0; f < 3; ++f)
      if (f != lit) CHECK(values[lit] > values[f] + 100);
    // Lambert: facing the light squarely gives ambient + diffuse = 255; turned away, ambient.
    CHECK(values[lit] == 255);
    CHECK(values[(lit + 1) % 3] == static_cast<int>(std::lround(255 * opt.ambient)));
  }
}

TEST_CASE("the top elevation sees the top of an asymmetric object, not its bottom", "[renderer]") {
  // A plate on a post below it, lit from straight above: its top face is bright, its underside
  // and the post's end dark. From above only bright object pixels can show; from below none.
  Mesh m = box_mesh({0, 0, 0.45f}, {1.2f, 1.2f, 0.1f});
  m.append(box_mesh({0, 0, -0.1f}, {0.25f, 0.25f, 1.0f}));
  using G = modelnet;
  RenderOptions opt;
  Renderer r(opt);
  std::vector<std::uint8_t> grid(G::grid_size);
  r.render_viewgrid<G>(m, Light{90, 0}, grid.data());
  auto bright = [&](int e) {
    int n = 0;
    for (int k = 0; k < G::pixels; ++k)
      n += grid[static_cast<std::size_t>(G::view_index(e, 0) * G::view_size + k)] > 200;
    return n;
  };
  CHECK(bright(G::elevations - 1) > G::pixels / 8);  // the lit top fills much of the view
  CHECK(bright(0) == 0);                             // from below: nothing lit
  // The centre pixel from above is the plate's lit top, from below the post's dark end.
  const int c = (G::height / 2) * G::width + G::width / 2;
  CHECK(grid[static_cast<std::size_t>(G::view_index(G::elevations - 1, 0) * G::view_size + c)] ==
        255);
  CHECK(grid[static_cast<std::size_t>(G::view_index(0, 0) * G::view_size + c)] < 40);
}

TEST_CASE("views of any size, bad sizes and options are rejected", "[renderer]") {
  const Mesh cube = box_mesh(Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(1.0f));
  RenderOptions opt;
  const auto img = render(cube, Camera::on_sphere(10, 0, opt.distance), {}, 20, 50, opt);
  CHECK(img.size() == 1000u);
  CHECK(img[0] == 0);            // background
  CHECK(img[10 * 50 + 25] > 0);  // object at the centre
  std::vector<std::uint8_t> buf(4);
  Renderer r(opt);
  CHECK_THROWS_WITH(r.render(cube, Camera::on_sphere(0, 0, 3), {}, 0, 4, buf.data()),
                    Catch::Contains("out of range"));
  opt.supersample = 0;
  CHECK_THROWS_AS(Renderer(opt), std::invalid_argument);
  Mesh broken = cube;
  broken.triangles.push_back({0, 1, 99});
  CHECK_THROWS_WITH(Renderer().render(broken, Camera::on_sphere(0, 0, 3), {}, 2, 2, buf.data()),
                    Catch::Contains("uses vertex 99"));
}

TEST_CASE("batch rendering is parallel and deterministic", "[renderer]") {
  using G = modelnet_16;
  std::vector<Mesh> meshes{box_mesh(Eigen::Vector3f::Zero(), {1, 0.5f, 0.2f}),
                           ellipsoid_mesh(Eigen::Vector3f::Zero(), {0.6f, 0.3f, 0.9f}),
                           cylinder_mesh({0, 0, -0.5f}, 0.4f, 1.0f)};
  std::vector<Light> lights{{-67.5, 45}, {22.5, 225}, {67.5, 45}};
  const auto a = render_viewgrids<G>(meshes, lights);
  // Inside a parallel_for body a nested parallel_for runs as one chunk: the serial result.
  ViewgridBatch<G, std::uint8_t> b;
  parallel_for(0, 2, [&](std::ptrdiff_t lo, std::ptrdiff_t, int) {
    if (lo == 0) b = render_viewgrids<G>(meshes, lights);
  });
  CHECK(a.storage() == b.storage());
  Renderer r;
  std::vector<std::uint8_t> one(G::grid_size);
  r.render_viewgrid<G>(meshes[1], lights[1], one.data());
  CHECK(std::equal(one.begin(), one.end(), a.data() + G::grid_size));
  CHECK_THROWS_WITH(render_viewgrids<G>(meshes, {}), Catch::Contains("3 meshes but 0 lights"));
}
