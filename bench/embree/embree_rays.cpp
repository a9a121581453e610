// The Embree half of the ray-for-ray comparison (bench/embree/README.md): reads the geometry and
// the ray sets that `lucent-rays` wrote, builds an Embree 3 scene (triangles; spheres as
// RTC_GEOMETRY_TYPE_SPHERE_POINT), traces every set on 1 and 2 threads (rtcIntersect1 for closest
// hits, rtcOccluded1 for shadow rays), and writes its hits beside lucent's and a JSON line of
// build seconds and million rays per second (medians of --repeat runs).
//
// Build: g++ -O3 -march=native -std=c++17 embree_rays.cpp -o embree_rays -lembree3 -lpthread
// Run:   embree_rays DIR [--repeat N]
#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace {

const uint32_t kMiss = 0xffffffffu;
const size_t kChunk = 256;

std::vector<char> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "embree_rays: cannot read %s\n", path.c_str());
    std::exit(1);
  }
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_file(const std::string& path, const void* data, size_t bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  if (!out) {
    std::fprintf(stderr, "embree_rays: cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

struct Reader {
  const char* at;
  template <typename T>
  T next() {
    T value;
    std::memcpy(&value, at, sizeof(T));
    at += sizeof(T);
    return value;
  }
};

struct Geometry {
  std::vector<float> triangles;  // 9 floats per triangle
  std::vector<uint32_t> triangle_shape;
  std::vector<float> spheres;  // x, y, z, r
  std::vector<uint32_t> sphere_shape;
};

Geometry read_geometry(const std::string& path) {
  std::vector<char> bytes = read_file(path);
  Reader r{bytes.data()};
  Geometry g;
  uint32_t triangles = r.next<uint32_t>(), spheres = r.next<uint32_t>();
  g.triangles.resize(size_t(triangles) * 9);
  for (float& f : g.triangles) f = r.next<float>();
  g.triangle_shape.resize(triangles);
  for (uint32_t& i : g.triangle_shape) i = r.next<uint32_t>();
  g.spheres.resize(size_t(spheres) * 4);
  for (float& f : g.spheres) f = r.next<float>();
  g.sphere_shape.resize(spheres);
  for (uint32_t& i : g.sphere_shape) i = r.next<uint32_t>();
  return g;
}

struct Ray {
  float ox, oy, oz, tnear, dx, dy, dz, tfar;
};

std::vector<Ray> read_rays(const std::string& path) {
  std::vector<char> bytes = read_file(path);
  Reader r{bytes.data()};
  std::vector<Ray> rays(r.next<uint32_t>());
  std::memcpy(rays.data(), r.at, rays.size() * sizeof(Ray));
  return rays;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Builds the scene on `device`; the geometry buffers are Embree's own (shared buffers would
// need padding), filled before the timed commit.
RTCScene build(RTCDevice device, const Geometry& g, double* seconds) {
  RTCScene scene = rtcNewScene(device);
  if (!g.triangle_shape.empty()) {
    RTCGeometry mesh = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    size_t n = g.triangle_shape.size();
    float* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
    std::memcpy(vertices, g.triangles.data(), 9 * n * sizeof(float));
    uint32_t* index = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        mesh, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), n));
    for (uint32_t i = 0; i < 3 * n; i++) index[i] = i;
    rtcCommitGeometry(mesh);
    rtcAttachGeometryByID(scene, mesh, 0);
    rtcReleaseGeometry(mesh);
  }
  if (!g.sphere_shape.empty()) {
    RTCGeometry points = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    size_t n = g.sphere_shape.size();
    float* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        points, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), n));
    std::memcpy(vertices, g.spheres.data(), 4 * n * sizeof(float));
    rtcCommitGeometry(points);
    rtcAttachGeometryByID(scene, points, 1);
    rtcReleaseGeometry(points);
  }
  auto start = std::chrono::steady_clock::now();
  rtcCommitScene(scene);
  *seconds = seconds_since(start);
  return scene;
}

// Traces `rays` on `threads` threads taking chunks in turn; writes (shape, t) per ray.
void trace(RTCScene scene, const Geometry& g, const std::vector<Ray>& rays, bool shadow,
           int threads, std::vector<uint32_t>* shape, std::vector<float>* t) {
  std::atomic<size_t> next{0};
  auto worker = [&]() {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (;;) {
      size_t begin = next.fetch_add(kChunk);
      if (begin >= rays.size()) return;
      size_t end = std::min(begin + kChunk, rays.size());
      for (size_t i = begin; i < end; i++) {
        const Ray& ray = rays[i];
        if (shadow) {
          RTCRay r;
          r.org_x = ray.ox, r.org_y = ray.oy, r.org_z = ray.oz, r.tnear = ray.tnear;
          r.dir_x = ray.dx, r.dir_y = ray.dy, r.dir_z = ray.dz, r.tfar = ray.tfar;
          r.time = 0.0f, r.mask = 0xffffffffu, r.id = 0, r.flags = 0;
          rtcOccluded1(scene, &context, &r);
          bool blocked = r.tfar < 0.0f;
          (*shape)[i] = blocked ? 1 : 0;
          (*t)[i] = blocked ? 1.0f : 0.0f;
        } else {
          RTCRayHit rh;
          rh.ray.org_x = ray.ox, rh.ray.org_y = ray.oy, rh.ray.org_z = ray.oz;
          rh.ray.tnear = ray.tnear;
          rh.ray.dir_x = ray.dx, rh.ray.dir_y = ray.dy, rh.ray.dir_z = ray.dz;
          rh.ray.tfar = ray.tfar;
          rh.ray.time = 0.0f, rh.ray.mask = 0xffffffffu, rh.ray.id = 0, rh.ray.flags = 0;
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(scene, &context, &rh);
          if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
            (*shape)[i] = kMiss;
            (*t)[i] = INFINITY;
          } else {
            const std::vector<uint32_t>& ids = rh.hit.geomID == 0 ? g.triangle_shape : g.sphere_shape;
            (*shape)[i] = ids[rh.hit.primID];
            (*t)[i] = rh.ray.tfar;
          }
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; i++) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: embree_rays DIR [--repeat N]\n");
    return 2;
  }
  std::string dir = argv[1];
  int repeat = 5;
  if (argc >= 4 && std::string(argv[2]) == "--repeat") repeat = std::max(1, std::atoi(argv[3]));
  Geometry g = read_geometry(dir + "/geometry.bin");
  std::string report = "{";
  RTCScene scenes[3] = {nullptr, nullptr, nullptr};
  RTCDevice devices[3] = {nullptr, nullptr, nullptr};
  for (int threads = 1; threads <= 2; threads++) {
    std::string config = "threads=" + std::to_string(threads);
    devices[threads] = rtcNewDevice(config.c_str());
    if (!devices[threads]) {
      std::fprintf(stderr, "embree_rays: no Embree device (%d)\n", rtcGetDeviceError(nullptr));
      return 1;
    }
    std::vector<double> times;
    for (int k = 0; k < std::min(repeat, 3); k++) {
      double seconds = 0.0;
      RTCScene scene = build(devices[threads], g, &seconds);
      times.push_back(seconds);
      if (scenes[threads]) rtcReleaseScene(scenes[threads]);
      scenes[threads] = scene;
    }
    char field[64];
    std::snprintf(field, sizeof field, "%s\"build_s_%d\": %.4f", threads == 1 ? "" : ", ",
                  threads, median(times));
    report += field;
  }
  for (const char* set : {"primary", "shadow", "bounce"}) {
    std::vector<Ray> rays = read_rays(dir + "/rays_" + set + ".bin");
    bool shadow = std::string(set) == "shadow";
    std::vector<uint32_t> shape(rays.size());
    std::vector<float> t(rays.size());
    for (int threads = 1; threads <= 2; threads++) {
      std::vector<double> times;
      for (int k = 0; k < repeat; k++) {
        auto start = std::chrono::steady_clock::now();
        trace(scenes[threads], g, rays, shadow, threads, &shape, &t);
        times.push_back(seconds_since(start));
      }
      char field[96];
      std::snprintf(field, sizeof field, ", \"%s_mrays_%d\": %.3f", set, threads,
                    rays.size() / median(times) / 1e6);
      report += field;
    }
    std::vector<char> bytes(rays.size() * 8);
    std::memcpy(bytes.data(), shape.data(), rays.size() * 4);
    std::memcpy(bytes.data() + rays.size() * 4, t.data(), rays.size() * 4);
    write_file(dir + "/embree_hits_" + set + ".bin", bytes.data(), bytes.size());
  }
  report += "}\n";
  write_file(dir + "/embree.json", report.data(), report.size());
  std::fputs(report.c_str(), stdout);
  for (int threads = 1; threads <= 2; threads++) {
    rtcReleaseScene(scenes[threads]);
    rtcReleaseDevice(devices[threads]);
  }
  return 0;
}
