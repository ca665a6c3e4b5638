#include "render.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "noise.h"

namespace survey::sim::internal {
namespace {

constexpr float kFar = 1e6f;

inline float Clamp01(double v) { return static_cast<float>(std::min(1.0, std::max(0.0, v))); }

// Coverage of one shape over its bounding box: alpha (anti-aliased) and
// `inside` (pixel centre inside: the label mask).
struct Coverage {
  cv::Rect roi;
  cv::Mat1f alpha;
  cv::Mat1b inside;
  bool empty() const { return roi.area() == 0; }
};

// Per-pixel minimum over shapes of the signed distance (pixels) to a union of
// capsules and discs, with the id of the nearest shape.
struct DistanceField {
  cv::Mat1f sd;
  cv::Mat1i id;
  explicit DistanceField(cv::Size size) : sd(size, kFar), id(size, -1) {}
};

class Frame {
 public:
  Frame(const SceneOptions& o, double shift_x_m, double shift_y_m)
      : gsd_(o.gsd_m),
        sx_(shift_x_m),
        sy_(shift_y_m),
        size_(static_cast<int>(std::lround(o.width_m / o.gsd_m)),
              static_cast<int>(std::lround(o.height_m / o.gsd_m))) {}

  Vec2 Px(const Vec2& local) const { return Vec2((local.x + sx_) / gsd_, -(local.y + sy_) / gsd_); }
  std::vector<Vec2> Px(const std::vector<Vec2>& local) const {
    std::vector<Vec2> out;
    out.reserve(local.size());
    for (const Vec2& p : local) out.push_back(Px(p));
    return out;
  }
  double Len(double metres) const { return metres / gsd_; }
  // A map-frame direction (east, north) in the pixel frame (right, down).
  static Vec2 Dir(const Vec2& map_dir) { return Vec2(map_dir.x, -map_dir.y); }
  cv::Size size() const { return size_; }
  double gsd() const { return gsd_; }

 private:
  double gsd_, sx_, sy_;
  cv::Size size_;
};

cv::Rect ClippedBox(double x0, double y0, double x1, double y1, cv::Size size) {
  const int c0 = std::max(0, static_cast<int>(std::floor(x0)));
  const int r0 = std::max(0, static_cast<int>(std::floor(y0)));
  const int c1 = std::min(size.width, static_cast<int>(std::ceil(x1)));
  const int r1 = std::min(size.height, static_cast<int>(std::ceil(y1)));
  if (c1 <= c0 || r1 <= r0) return cv::Rect();
  return cv::Rect(c0, r0, c1 - c0, r1 - r0);
}

Coverage PolygonCoverage(const std::vector<Vec2>& poly, cv::Size size) {
  Coverage c;
  if (poly.size() < 3) return c;
  const Box b = BoundsOf(poly);
  c.roi = ClippedBox(b.x0 - 2.0, b.y0 - 2.0, b.x1 + 2.0, b.y1 + 2.0, size);
  if (c.empty()) return c;
  c.inside = cv::Mat1b::zeros(c.roi.size());
  // Scanline fill at pixel centres (even-odd rule).
  std::vector<double> xs;
  const size_t n = poly.size();
  for (int r = c.roi.y; r < c.roi.y + c.roi.height; ++r) {
    const double yc = r + 0.5;
    xs.clear();
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
      const Vec2& a = poly[j];
      const Vec2& bb = poly[i];
      if ((a.y > yc) != (bb.y > yc)) xs.push_back(a.x + (yc - a.y) * (bb.x - a.x) / (bb.y - a.y));
    }
    std::sort(xs.begin(), xs.end());
    uint8_t* row = c.inside.ptr<uint8_t>(r - c.roi.y);
    for (size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int cs = std::max(c.roi.x, static_cast<int>(std::ceil(xs[k] - 0.5)));
      const int ce = std::min(c.roi.x + c.roi.width, static_cast<int>(std::ceil(xs[k + 1] - 0.5)));
      for (int col = cs; col < ce; ++col) row[col - c.roi.x] = 1;
    }
  }
  // Distance to the outline near the edges, for anti-aliasing.
  cv::Mat1f dist(c.roi.size(), 1.5f);
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = poly[j];
    const Vec2& bb = poly[i];
    const cv::Rect e = ClippedBox(std::min(a.x, bb.x) - 1.5,
                                  std::min(a.y, bb.y) - 1.5,
                                  std::max(a.x, bb.x) + 1.5,
                                  std::max(a.y, bb.y) + 1.5,
                                  size) &
                       c.roi;
    for (int r = e.y; r < e.y + e.height; ++r) {
      float* drow = dist.ptr<float>(r - c.roi.y);
      for (int col = e.x; col < e.x + e.width; ++col) {
        const float d = static_cast<float>(PointSegmentDistance(Vec2(col + 0.5, r + 0.5), a, bb));
        float& v = drow[col - c.roi.x];
        if (d < v) v = d;
      }
    }
  }
  c.alpha.create(c.roi.size());
  for (int r = 0; r < c.roi.height; ++r) {
    const uint8_t* in = c.inside.ptr<uint8_t>(r);
    const float* d = dist.ptr<float>(r);
    float* a = c.alpha.ptr<float>(r);
    for (int col = 0; col < c.roi.width; ++col) {
      a[col] = in[col] ? std::min(1.0f, 0.5f + d[col]) : std::max(0.0f, 0.5f - d[col]);
    }
  }
  return c;
}

void AddSegment(
    DistanceField* f, const Vec2& a, const Vec2& b, double half_width, int id, double reach) {
  const double m = half_width + reach;
  const cv::Rect box = ClippedBox(std::min(a.x, b.x) - m,
                                  std::min(a.y, b.y) - m,
                                  std::max(a.x, b.x) + m,
                                  std::max(a.y, b.y) + m,
                                  f->sd.size());
  for (int r = box.y; r < box.y + box.height; ++r) {
    float* sd = f->sd.ptr<float>(r);
    int* ids = f->id.ptr<int>(r);
    for (int c = box.x; c < box.x + box.width; ++c) {
      const float d =
          static_cast<float>(PointSegmentDistance(Vec2(c + 0.5, r + 0.5), a, b) - half_width);
      if (d < sd[c]) {
        sd[c] = d;
        ids[c] = id;
      }
    }
  }
}

void AddPolyline(DistanceField* f, const Polyline& px, double half_width, int id, double reach) {
  const Polyline dense = Densified(px, 12.0);
  for (size_t i = 1; i < dense.size(); ++i)
    AddSegment(f, dense[i - 1], dense[i], half_width, id, reach);
}

void AddDisc(DistanceField* f, const Vec2& centre, double radius, int id, double reach) {
  AddSegment(f, centre, centre, radius, id, reach);
}

// Paint (thin lines): area coverage of a band of half width `hw` under a
// one-pixel box filter across it, combined by maximum.
void AddPaint(cv::Mat1f* paint, const Vec2& a, const Vec2& b, double hw) {
  const double m = hw + 1.0;
  const cv::Rect box = ClippedBox(std::min(a.x, b.x) - m,
                                  std::min(a.y, b.y) - m,
                                  std::max(a.x, b.x) + m,
                                  std::max(a.y, b.y) + m,
                                  paint->size());
  for (int r = box.y; r < box.y + box.height; ++r) {
    float* p = paint->ptr<float>(r);
    for (int c = box.x; c < box.x + box.width; ++c) {
      const double d = PointSegmentDistance(Vec2(c + 0.5, r + 0.5), a, b);
      const float cov = Clamp01(std::min(d + 0.5, hw) - std::max(d - 0.5, -hw));
      if (cov > p[c]) p[c] = cov;
    }
  }
}

void AddPaintLine(cv::Mat1f* paint, const Polyline& px, double hw) {
  for (size_t i = 1; i < px.size(); ++i) AddPaint(paint, px[i - 1], px[i], hw);
}

class Renderer {
 public:
  Renderer(const Network& net,
           const EpochGraph& graph,
           const SitePlan& plan,
           const std::vector<Polygon>& glare,
           const SceneOptions& o,
           const EpochLook& look,
           double sx,
           double sy)
      : net_(net),
        graph_(graph),
        plan_(plan),
        glare_(glare),
        o_(o),
        look_(look),
        frame_(o, sx, sy),
        rng_(look.noise_seed),
        cvrng_(look.noise_seed) {
    const double az = look.sun_azimuth_deg * kRadPerDeg;
    sun_map_ = Vec2(std::sin(az), std::cos(az));
    sun_px_ = Frame::Dir(sun_map_);
  }

  EpochRender Run();

 private:
  // Blends `colour(c, r)` over the canvas with the coverage's alpha (times
  // `opacity`) and writes `label` (if non-zero) where the centre is inside.
  template <typename ColourFn>
  void Composite(const Coverage& cov, uint8_t label, ColourFn colour, float opacity = 1.0f) {
    if (cov.empty()) return;
    for (int r = 0; r < cov.roi.height; ++r) {
      const int y = r + cov.roi.y;
      const float* a = cov.alpha.ptr<float>(r);
      const uint8_t* in = cov.inside.ptr<uint8_t>(r);
      cv::Vec3f* px = rgb_.ptr<cv::Vec3f>(y);
      uint8_t* lab = labels_.ptr<uint8_t>(y);
      for (int c = 0; c < cov.roi.width; ++c) {
        const float alpha = a[c] * opacity;
        const int x = c + cov.roi.x;
        if (alpha > 0.0f) {
          const cv::Vec3f col = colour(x, y);
          px[x] += alpha * (col - px[x]);
        }
        if (label != 0 && in[c]) lab[x] = label;
      }
    }
  }

  void MakeNoise();
  void Ground();
  void Soil();
  void Footpath();
  void Water();
  void Sidewalks(const DistanceField& sidewalk_field, const DistanceField& road_field);
  void Driveways();
  void Parking();
  void Roads(const DistanceField& road_field);
  void Markings(const DistanceField& road_field);
  void Shadows();
  void Houses();
  void Trees();
  void Finish(EpochRender* out);

  cv::Vec3f Asphalt(int x, int y, double grey, const cv::Vec3d& tint) const {
    const double tex = 1.0 + 0.045 * n1_(y, x) + 0.035 * n4_(y, x) + 0.04 * n20_(y, x);
    const double grain = 4.0 * nf_(y, x);
    return cv::Vec3f(static_cast<float>((grey + tint[0]) * tex + grain),
                     static_cast<float>((grey + tint[1]) * tex + grain),
                     static_cast<float>((grey + tint[2]) * tex + grain + 0.6 * nf2_(y, x)));
  }

  const Network& net_;
  const EpochGraph& graph_;
  const SitePlan& plan_;
  const std::vector<Polygon>& glare_;
  const SceneOptions& o_;
  const EpochLook& look_;
  Frame frame_;
  Rng rng_;
  cv::RNG cvrng_;
  Vec2 sun_map_, sun_px_;
  cv::Mat3f rgb_;
  cv::Mat1b labels_;
  cv::Mat1f nf_, nf2_, n1_, n4_, n20_, nc_;
};

void Renderer::MakeNoise() {
  const cv::Size size = frame_.size();
  nf_ = NoiseField(cvrng_, size, 0.6);
  nf2_ = NoiseField(cvrng_, size, 0.6);
  n1_ = NoiseField(cvrng_, size, frame_.Len(0.8));
  n4_ = NoiseField(cvrng_, size, frame_.Len(3.0));
  n20_ = NoiseField(cvrng_, size, frame_.Len(15.0));
  nc_ = NoiseField(cvrng_, size, frame_.Len(0.45));
}

void Renderer::Ground() {
  const cv::Vec3d lush(74, 108, 50), dry(146, 136, 88);
  for (int y = 0; y < rgb_.rows; ++y) {
    cv::Vec3f* px = rgb_.ptr<cv::Vec3f>(y);
    for (int x = 0; x < rgb_.cols; ++x) {
      const double mix = Clamp01(look_.dryness + 0.22 * n20_(y, x) + 0.08 * n4_(y, x));
      const double tex = 1.0 + 0.07 * n1_(y, x) + 0.06 * nf_(y, x);
      const double chroma = 2.5 * nf2_(y, x);
      for (int c = 0; c < 3; ++c) {
        px[x][c] = static_cast<float>((lush[c] * (1.0 - mix) + dry[c] * mix) * tex);
      }
      px[x][0] += static_cast<float>(chroma);
      px[x][2] -= static_cast<float>(chroma);
    }
  }
  labels_.setTo(kTruthGreenery);
}

void Renderer::Soil() {
  for (const Polygon& soil : plan_.soil_m) {
    Composite(PolygonCoverage(frame_.Px(soil), frame_.size()), kTruthBackground, [&](int x, int y) {
      const double tex = 1.0 + 0.06 * n1_(y, x) + 0.05 * nf_(y, x) + 0.05 * n4_(y, x);
      return cv::Vec3f(static_cast<float>(138 * tex),
                       static_cast<float>(112 * tex),
                       static_cast<float>(84 * tex));
    });
  }
}

void Renderer::Footpath() {
  if (plan_.footpath_m.size() < 2) return;
  DistanceField f(frame_.size());
  AddPolyline(&f, frame_.Px(plan_.footpath_m), frame_.Len(0.5 * plan_.footpath_width_m), 0, 1.5);
  for (int y = 0; y < rgb_.rows; ++y) {
    const float* sd = f.sd.ptr<float>(y);
    cv::Vec3f* px = rgb_.ptr<cv::Vec3f>(y);
    uint8_t* lab = labels_.ptr<uint8_t>(y);
    for (int x = 0; x < rgb_.cols; ++x) {
      const float a = Clamp01(0.5 - sd[x]);
      if (a <= 0.0f) continue;
      const double tex = 1.0 + 0.05 * nf_(y, x) + 0.04 * n1_(y, x);
      const cv::Vec3f col(static_cast<float>(186 * tex),
                          static_cast<float>(175 * tex),
                          static_cast<float>(150 * tex));
      px[x] += a * (col - px[x]);
      if (sd[x] < 0.0f) lab[x] = kTruthBackground;
    }
  }
}

void Renderer::Water() {
  if (plan_.water_m.empty()) return;
  // Dark blue-green, smooth: broad tonal variation and faint ripples, but
  // little local variance (unlike greenery).
  // Deep water is bluer, shallow or algae-rich water greener; the mix varies
  // smoothly over the lake.
  const double w = look_.water_shift;
  const cv::Vec3d deep(30 + 1.5 * w, 56 + 1.0 * w, 80 - 1.5 * w);
  const cv::Vec3d shallow(48 + 1.5 * w, 74 + 1.0 * w, 64 - 1.5 * w);
  Composite(
      PolygonCoverage(frame_.Px(plan_.water_m), frame_.size()), kTruthWater, [&](int x, int y) {
        const double mix = Clamp01(0.45 + 0.3 * n20_(y, x) + 0.15 * n4_(y, x));
        const double tone = 1.0 + 0.04 * n4_(y, x);
        const double fine = 1.6 * n1_(y, x) + 1.0 * nf_(y, x);
        cv::Vec3f col;
        for (int c = 0; c < 3; ++c) {
          col[c] = static_cast<float>((deep[c] * (1.0 - mix) + shallow[c] * mix) * tone + fine);
        }
        return col;
      });
  for (const Polygon& g : glare_) {
    const std::vector<Vec2> px = frame_.Px(g);
    const Vec2 c = Centroid(px);
    double radius = 0.0;
    for (const Vec2& p : px) radius = std::max(radius, Norm(p - c));
    const double brightness = rng_.Uniform(0.78, 1.0);
    Composite(PolygonCoverage(px, frame_.size()), kTruthGlare, [&](int x, int y) {
      // Brightest in the middle, still well above the water at the rim.
      const double q = Norm(Vec2(x + 0.5, y + 0.5) - c) / std::max(1.0, radius);
      const double v = brightness * (0.88 + 0.12 * (1.0 - q * q)) + 0.02 * nf_(y, x);
      return cv::Vec3f(
          static_cast<float>(200 * v), static_cast<float>(207 * v), static_cast<float>(214 * v));
    });
  }
}

void Renderer::Sidewalks(const DistanceField& f, const DistanceField& all) {
  // The band around streets with sidewalks that is also the band around all
  // streets: no sidewalk runs into another street's verge or median.
  const double b0 = frame_.Len(plan_.verge_m), b1 = frame_.Len(plan_.verge_m + plan_.sidewalk_m);
  for (int y = 0; y < rgb_.rows; ++y) {
    const float* sd = f.sd.ptr<float>(y);
    const float* sd_all = all.sd.ptr<float>(y);
    cv::Vec3f* px = rgb_.ptr<cv::Vec3f>(y);
    uint8_t* lab = labels_.ptr<uint8_t>(y);
    for (int x = 0; x < rgb_.cols; ++x) {
      const double d = sd[x], da = sd_all[x];
      if (d > b1 + 1.0 || d < b0 - 1.0) continue;
      const float a = std::min(Clamp01(std::min(d + 0.5, b1) - std::max(d - 0.5, b0)),
                               Clamp01(std::min(da + 0.5, b1) - std::max(da - 0.5, b0)));
      if (a <= 0.0f) continue;
      const double tex = 1.0 + 0.035 * n4_(y, x) + 0.03 * nf_(y, x);
      const cv::Vec3f col(static_cast<float>(192 * tex),
                          static_cast<float>(188 * tex),
                          static_cast<float>(178 * tex));
      px[x] += a * (col - px[x]);
      if (d > b0 && d < b1 && da > b0 && da < b1) lab[x] = kTruthBackground;
    }
  }
}

void Renderer::Driveways() {
  for (const Driveway& d : plan_.driveways) {
    if (d.first_epoch > look_.epoch) continue;
    Composite(PolygonCoverage(frame_.Px(d.outline_m), frame_.size()),
              kTruthBackground,
              [&](int x, int y) {
                const double tex = 1.0 + 0.04 * n4_(y, x) + 0.035 * nf_(y, x);
                return cv::Vec3f(static_cast<float>(190 * tex),
                                 static_cast<float>(185 * tex),
                                 static_cast<float>(174 * tex));
              });
  }
}

void Renderer::Parking() {
  static const cv::Vec3d kCars[] = {{228, 228, 226},
                                    {30, 31, 35},
                                    {168, 170, 174},
                                    {146, 30, 32},
                                    {38, 58, 128},
                                    {98, 99, 104},
                                    {210, 205, 190},
                                    {60, 90, 60}};
  for (const ParkingLot& lot : plan_.parking) {
    const Coverage cov = PolygonCoverage(frame_.Px(lot.outline_m), frame_.size());
    Composite(cov, kTruthParking, [&](int x, int y) {
      return Asphalt(x, y, lot.asphalt_grey + look_.asphalt_shift, cv::Vec3d(0, 0, 1));
    });
    if (cov.empty()) continue;
    cv::Mat1f paint = cv::Mat1f::zeros(frame_.size());
    for (const Polyline& line : lot.stall_lines_m) {
      AddPaintLine(&paint, frame_.Px(line), frame_.Len(0.06));
    }
    for (int r = 0; r < cov.roi.height; ++r) {
      const int y = r + cov.roi.y;
      cv::Vec3f* px = rgb_.ptr<cv::Vec3f>(y);
      for (int c = 0; c < cov.roi.width; ++c) {
        const int x = c + cov.roi.x;
        const float a = paint(y, x) * cov.alpha(r, c) * 0.85f;
        if (a > 0.0f) px[x] += a * (cv::Vec3f(225, 225, 220) - px[x]);
      }
    }
    for (const StallSlot& slot : lot.slots) {
      if (!rng_.Chance(look_.car_fill)) continue;
      const cv::Vec3d body = kCars[rng_.Int(0, 7)];
      const Vec2 c = slot.centre_m + LeftNormal(slot.axis) * rng_.Uniform(-0.15, 0.15);
      const Vec2 axis = Rotate(slot.axis, rng_.Uniform(-0.05, 0.05));
      const Polygon car = OrientedRectangle(c, axis, 2.25, 0.88);
      // Cars are what is visible there: background, not parking asphalt.
      Composite(
          PolygonCoverage(frame_.Px(car), frame_.size()), kTruthBackground, [&](int x, int y) {
            const float t = static_cast<float>(2.0 * nf_(y, x));
            return cv::Vec3f(static_cast<float>(body[0]) + t,
                             static_cast<float>(body[1]) + t,
                             static_cast<float>(body[2]) + t);
          });
      const Polygon glass = OrientedRectangle(c + axis * 0.2, axis, 1.0, 0.7);
      const double k = body[0] + body[1] + body[2] < 200 ? 1.6 : 0.45;
      Composite(PolygonCoverage(frame_.Px(glass), frame_.size()), 0, [&](int, int) {
        return cv::Vec3f(static_cast<float>(std::min(255.0, body[0] * k + 10)),
                         static_cast<float>(std::min(255.0, body[1] * k + 10)),
                         static_cast<float>(std::min(255.0, body[2] * k + 14)));
      });
    }
  }
}

void Renderer::Roads(const DistanceField& f) {
  // Per-street asphalt of this epoch: fresh asphalt is dark and lightens.
  std::vector<double> grey(net_.streets.size());
  std::vector<double> half_width(net_.streets.size());
  for (size_t s = 0; s < net_.streets.size(); ++s) {
    const Street& st = net_.streets[s];
    const int age = look_.epoch - st.built_epoch;
    grey[s] = st.built_epoch > 0 && age == 0   ? st.asphalt_grey * 0.7
              : st.built_epoch > 0 && age == 1 ? st.asphalt_grey * 0.85
                                               : st.asphalt_grey + look_.asphalt_shift;
    half_width[s] = 0.5 * st.width_m;
  }
  const double gsd = frame_.gsd();
  for (int y = 0; y < rgb_.rows; ++y) {
    const float* sd = f.sd.ptr<float>(y);
    const int* ids = f.id.ptr<int>(y);
    cv::Vec3f* px = rgb_.ptr<cv::Vec3f>(y);
    uint8_t* lab = labels_.ptr<uint8_t>(y);
    for (int x = 0; x < rgb_.cols; ++x) {
      const float a = Clamp01(0.5 - sd[x]);
      if (a <= 0.0f) continue;
      const int s = ids[x];
      cv::Vec3f col = Asphalt(x, y, grey[s], net_.streets[s].asphalt_tint);
      // Wheel paths: slightly darker bands in each lane.
      const double hw = half_width[s];
      const double lateral = std::abs(sd[x] * gsd + hw);
      const double lane = 0.5 * hw;
      const double dp =
          std::min(std::abs(lateral - (lane - 0.85)), std::abs(lateral - (lane + 0.85)));
      col *= static_cast<float>(1.0 - 0.06 * std::exp(-dp * dp / (2.0 * 0.35 * 0.35)));
      px[x] += a * (col - px[x]);
      if (sd[x] < 0.0f) lab[x] = kTruthRoad;
    }
  }
}

void Renderer::Markings(const DistanceField& road_field) {
  cv::Mat1f white = cv::Mat1f::zeros(frame_.size());
  cv::Mat1f yellow = cv::Mat1f::zeros(frame_.size());
  const double hw_line = frame_.Len(0.1);
  for (const Chain& chain : graph_.chains) {
    const Street& st = net_.streets[chain.street];
    if (st.markings == Markings::kNone) continue;
    const Polyline& line = chain.points_m;
    const double len = PolylineLength(line);
    double s0 = chain.clear_from_m + 1.0, s1 = len - chain.clear_to_m - 1.0;
    const double w = st.width_m;
    // Zebra crossings at some junction approaches of wide streets.
    for (int end = 0; end < 2; ++end) {
      const double clear = end == 0 ? chain.clear_from_m : chain.clear_to_m;
      if (w < 8.5 || clear <= 0.0 || (end == 1 && chain.bulb_radius_m > 0.0)) continue;
      if (!rng_.Chance(0.2)) continue;
      const double sa = end == 0 ? clear + 1.0 : len - clear - 4.0;
      if (sa < 0.0 || sa + 3.0 > len) continue;
      const Vec2 p = PointAt(line, sa + 1.5), t = TangentAt(line, sa + 1.5), n = LeftNormal(t);
      for (double off = -0.5 * w + 0.9; off <= 0.5 * w - 0.9; off += 1.1) {
        AddPaint(&white,
                 frame_.Px(p + n * off - t * 1.4),
                 frame_.Px(p + n * off + t * 1.4),
                 frame_.Len(0.25));
      }
      if (end == 0) s0 = std::max(s0, sa + 4.5);
      if (end == 1) s1 = std::min(s1, sa - 1.5);
    }
    if (s1 - s0 < 4.0) continue;
    cv::Mat1f* centre_paint =
        st.yellow_centre && st.markings != Markings::kCarriageway ? &yellow : &white;
    const double dash = 3.0, gap = st.markings == Markings::kCarriageway ? 6.0 : 5.0;
    for (double s = s0 + rng_.Uniform(0.0, gap); s < s1; s += dash + gap) {
      AddPaintLine(centre_paint, frame_.Px(SubPolyline(line, s, std::min(s + dash, s1))), hw_line);
    }
    if (st.markings == Markings::kCentreAndEdges || st.markings == Markings::kCarriageway) {
      const double inset = st.markings == Markings::kCarriageway ? 0.4 : 0.5;
      const Polyline mid = SubPolyline(line, s0, s1);
      for (int side = -1; side <= 1; side += 2) {
        AddPaintLine(&white, frame_.Px(OffsetPolyline(mid, side * (0.5 * w - inset))), hw_line);
      }
    }
  }
  // Worn paint, only on the carriageway.
  for (int y = 0; y < rgb_.rows; ++y) {
    const float* sd = road_field.sd.ptr<float>(y);
    const float* wp = white.ptr<float>(y);
    const float* yp = yellow.ptr<float>(y);
    cv::Vec3f* px = rgb_.ptr<cv::Vec3f>(y);
    for (int x = 0; x < rgb_.cols; ++x) {
      if (wp[x] <= 0.0f && yp[x] <= 0.0f) continue;
      const float road = Clamp01(0.5 - sd[x]);
      const float wear = Clamp01(0.8 + 0.2 * n1_(y, x)) * road;
      if (wp[x] > 0.0f) px[x] += (wp[x] * wear) * (cv::Vec3f(226, 226, 220) - px[x]);
      if (yp[x] > 0.0f) px[x] += (yp[x] * wear) * (cv::Vec3f(214, 182, 70) - px[x]);
    }
  }
}

void Renderer::Shadows() {
  if (!o_.shadows) return;
  cv::Mat1b mask = cv::Mat1b::zeros(frame_.size());
  const double el = std::max(15.0, look_.sun_elevation_deg) * kRadPerDeg;
  const Vec2 away = -sun_map_;  // shadows fall away from the sun
  auto draw = [&](const std::vector<Vec2>& local) {
    std::vector<cv::Point> pts;
    std::vector<cv::Point> hull;
    for (const Vec2& p : local) {
      const Vec2 q = frame_.Px(p);
      pts.emplace_back(static_cast<int>(std::lround((q.x - 0.5) * 16.0)),
                       static_cast<int>(std::lround((q.y - 0.5) * 16.0)));
    }
    cv::convexHull(pts, hull);
    if (hull.size() >= 3) cv::fillConvexPoly(mask, hull, cv::Scalar(255), cv::LINE_AA, 4);
  };
  for (const House& h : plan_.houses) {
    if (h.first_epoch > look_.epoch) continue;
    const Vec2 off = away * (h.height_m / std::tan(el));
    std::vector<Vec2> pts = h.footprint_m;
    for (const Vec2& p : h.footprint_m) pts.push_back(p + off);
    draw(pts);
  }
  for (const Tree& t : plan_.trees) {
    if (!t.ExistsIn(look_.epoch)) continue;
    const double len = t.height_m / std::tan(el);
    std::vector<Vec2> pts;
    for (const Vec2& p : t.crown_m) {
      pts.push_back(p + away * (0.35 * len));
      pts.push_back(p + away * (0.85 * len));
    }
    draw(pts);
  }
  cv::Mat1f s;
  mask.convertTo(s, CV_32F, 1.0 / 255.0);
  const double penumbra = std::max(0.5, frame_.Len(0.3));
  cv::GaussianBlur(s, s, cv::Size(), penumbra, penumbra, cv::BORDER_REFLECT);
  const float k = static_cast<float>(look_.shadow_strength);
  for (int y = 0; y < rgb_.rows; ++y) {
    const float* sp = s.ptr<float>(y);
    cv::Vec3f* px = rgb_.ptr<cv::Vec3f>(y);
    for (int x = 0; x < rgb_.cols; ++x) {
      if (sp[x] <= 0.0f) continue;
      const float d = k * sp[x];
      // Skylight keeps shadows a little blue.
      px[x][0] *= 1.0f - d;
      px[x][1] *= 1.0f - 0.96f * d;
      px[x][2] *= 1.0f - 0.9f * d;
    }
  }
}

void Renderer::Houses() {
  for (const House& h : plan_.houses) {
    if (h.first_epoch > look_.epoch) continue;
    const Coverage foot = PolygonCoverage(frame_.Px(h.footprint_m), frame_.size());
    if (foot.empty()) continue;
    const uint8_t label = h.road_like ? kTruthRoadLikeRoof : kTruthBackground;
    const cv::Vec3d base = h.roof_rgb;
    auto roof_colour = [&](double shade) {
      return [&, shade](int x, int y) {
        double tex, grain;
        if (h.road_like) {
          tex = 1.0 + 0.045 * n1_(y, x) + 0.03 * n4_(y, x);
          grain = 4.0 * nf_(y, x);
        } else if (h.roof == RoofKind::kFlat) {
          tex = 1.0 + 0.03 * n1_(y, x);
          grain = 3.0 * nf_(y, x);
        } else {
          tex = 1.0 + 0.05 * n1_(y, x) + 0.04 * nc_(y, x);
          grain = 3.0 * nf_(y, x);
        }
        return cv::Vec3f(static_cast<float>(base[0] * shade * tex + grain),
                         static_cast<float>(base[1] * shade * tex + grain),
                         static_cast<float>(base[2] * shade * tex + grain));
      };
    };
    const Vec2 u = h.axis, v = LeftNormal(h.axis);
    const double L = h.half_along_m, W = h.half_across_m;
    auto at = [&](double a, double b) { return h.centre_m + u * a + v * b; };
    auto facet = [&](const Polygon& poly, const Vec2& downslope) {
      const double shade = 1.0 + 0.28 * Dot(downslope, sun_map_);
      Composite(PolygonCoverage(frame_.Px(poly), frame_.size()), 0, roof_colour(shade));
    };
    if (h.roof == RoofKind::kFlat) {
      Composite(foot, 0, roof_colour(h.road_like ? 0.93 : 0.82));
      const Polygon inner = OffsetPolygon(h.footprint_m, -0.6);
      Composite(PolygonCoverage(frame_.Px(inner), frame_.size()), 0, roof_colour(1.0));
    } else {
      Composite(foot, 0, roof_colour(1.0));
      if (h.roof == RoofKind::kGable || L - W < 0.5) {
        facet({at(-L, 0), at(L, 0), at(L, W), at(-L, W)}, v);
        facet({at(-L, -W), at(L, -W), at(L, 0), at(-L, 0)}, -v);
      } else {
        const double r = L - W;
        facet({at(-r, 0), at(r, 0), at(L, W), at(-L, W)}, v);
        facet({at(-L, -W), at(L, -W), at(r, 0), at(-r, 0)}, -v);
        facet({at(r, 0), at(L, -W), at(L, W)}, u);
        facet({at(-r, 0), at(-L, W), at(-L, -W)}, -u);
      }
    }
    // Label by footprint only (the facets tile it).
    for (int r = 0; r < foot.roi.height; ++r) {
      const uint8_t* in = foot.inside.ptr<uint8_t>(r);
      uint8_t* lab = labels_.ptr<uint8_t>(r + foot.roi.y);
      for (int c = 0; c < foot.roi.width; ++c) {
        if (in[c]) lab[c + foot.roi.x] = label;
      }
    }
  }
}

void Renderer::Trees() {
  const double f = look_.foliage_shift;
  for (const Tree& t : plan_.trees) {
    if (!t.ExistsIn(look_.epoch)) continue;
    const Vec2 c = frame_.Px(t.centre_m);
    const double r = frame_.Len(t.radius_m);
    const cv::Vec3d base(t.rgb[0] * (1.0 + 0.10 * f) + 4.0 * f,
                         t.rgb[1] * (1.0 + 0.03 * f),
                         t.rgb[2] * (1.0 - 0.05 * f));
    Composite(
        PolygonCoverage(frame_.Px(t.crown_m), frame_.size()), kTruthGreenery, [&](int x, int y) {
          const Vec2 q = (Vec2(x + 0.5, y + 0.5) - c) * (1.0 / r);
          const double shade = std::max(
              0.25,
              0.95 + 0.3 * Dot(q, sun_px_) - 0.22 * Dot(q, q) + 0.3 * nc_(y, x) + 0.1 * n1_(y, x));
          return cv::Vec3f(static_cast<float>(base[0] * shade),
                           static_cast<float>(base[1] * shade),
                           static_cast<float>(base[2] * shade));
        });
  }
}

void Renderer::Finish(EpochRender* out) {
  // Optics: a slight blur, then radiometry and sensor noise.
  cv::GaussianBlur(rgb_, rgb_, cv::Size(), 0.3, 0.3, cv::BORDER_REFLECT);
  std::vector<cv::Mat1f> noise;
  for (int c = 0; c < 3; ++c) noise.push_back(NoiseField(cvrng_, frame_.size(), 0.0));
  const cv::Vec3d haze_rgb(165, 172, 184);
  out->image.create(frame_.size(), CV_8UC3);
  for (int y = 0; y < rgb_.rows; ++y) {
    const cv::Vec3f* px = rgb_.ptr<cv::Vec3f>(y);
    cv::Vec3b* o = out->image.ptr<cv::Vec3b>(y);
    for (int x = 0; x < rgb_.cols; ++x) {
      cv::Vec3b bgr;
      for (int c = 0; c < 3; ++c) {
        double v = px[x][c] * look_.gain[c];
        v = (v - 110.0) * look_.contrast + 110.0 + look_.offset;
        v = v * (1.0 - look_.haze) + haze_rgb[c] * look_.haze;
        v += look_.sensor_noise * noise[c](y, x);
        bgr[2 - c] = cv::saturate_cast<uint8_t>(v);
      }
      o[x] = bgr;
    }
  }
  out->labels = labels_;
}

EpochRender Renderer::Run() {
  const cv::Size size = frame_.size();
  rgb_.create(size);
  labels_.create(size);
  MakeNoise();
  // Street surfaces of this epoch, and the sidewalk band around streets that
  // have sidewalks.
  DistanceField roads(size), sidewalks(size);
  const double sidewalk_reach = frame_.Len(plan_.verge_m + plan_.sidewalk_m) + 1.5;
  for (const Edge& e : net_.edges) {
    if (!e.ActiveIn(look_.epoch)) continue;
    const Street& st = net_.streets[e.street];
    const Polyline px = frame_.Px(e.points_m);
    const double hw = frame_.Len(0.5 * st.width_m);
    AddPolyline(&roads, px, hw, e.street, sidewalk_reach);
    if (st.sidewalks) AddPolyline(&sidewalks, px, hw, e.street, sidewalk_reach);
    if (e.bulb_radius_m > 0.0) {
      const Vec2 c = frame_.Px(net_.nodes_m[e.to]);
      AddDisc(&roads, c, frame_.Len(e.bulb_radius_m), e.street, sidewalk_reach);
      if (st.sidewalks)
        AddDisc(&sidewalks, c, frame_.Len(e.bulb_radius_m), e.street, sidewalk_reach);
    }
  }
  Ground();
  Soil();
  Footpath();
  Water();
  Sidewalks(sidewalks, roads);
  Driveways();
  Parking();
  Roads(roads);
  Markings(roads);
  Shadows();
  Houses();
  Trees();
  EpochRender out;
  Finish(&out);
  return out;
}

}  // namespace

EpochRender RenderEpoch(const Network& network,
                        const EpochGraph& graph,
                        const SitePlan& plan,
                        const std::vector<Polygon>& glare_m,
                        const SceneOptions& options,
                        const EpochLook& look,
                        double shift_x_m,
                        double shift_y_m) {
  Renderer renderer(network, graph, plan, glare_m, options, look, shift_x_m, shift_y_m);
  return renderer.Run();
}

}  // namespace survey::sim::internal
