#include <cmath>

#include "survey/flight/recording.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

#include "json_fields.h"

namespace survey::flight {
namespace internal {
namespace {

int Size(JsonFields& f, const std::string& key) {
  const int64_t v = f.Integer(key);
  if (v < 16 || v > 16384) f.Fail(key, StrCat("must be in [16, 16384], got ", v));
  return static_cast<int>(v);
}

}  // namespace

geo::PinholeCamera CameraFromJson(JsonFields& f) {
  const int width = Size(f, "width_px");
  const int height = Size(f, "height_px");
  geo::PinholeCamera camera;
  const bool has_fov = f.Has("hfov_deg");
  const bool has_k = f.Has("fx_px") || f.Has("fy_px") || f.Has("cx_px") || f.Has("cy_px");
  if (has_fov && has_k) f.Fail("hfov_deg", "give either hfov_deg or fx_px/fy_px/cx_px/cy_px");
  if (!has_fov && !has_k) f.Fail("hfov_deg", "missing (or fx_px, fy_px, cx_px, cy_px)");
  try {
    if (has_fov) {
      const double hfov = f.Number("hfov_deg");
      if (!(hfov > 0.0 && hfov < 170.0))
        f.Fail("hfov_deg", StrCat("must be in (0, 170), got ", hfov));
      camera = geo::PinholeCamera::FromHfov(width, height, hfov);
    } else {
      camera.width_px = width;
      camera.height_px = height;
      camera.fx_px = f.Number("fx_px");
      camera.fy_px = f.Number("fy_px");
      camera.cx_px = f.Number("cx_px");
      camera.cy_px = f.Number("cy_px");
      camera.Check();
    }
  } catch (const OptionError& e) {
    throw InputError(StrCat(f.file(), ": ", e.what()));
  }
  if (auto mount = f.OptionalString("mount"); mount && *mount != "nadir") {
    f.Fail("mount", StrCat("must be \"nadir\", got \"", *mount, "\""));
  }
  f.CheckNoUnknownFields();
  return camera;
}

}  // namespace internal

geo::PinholeCamera ReadCameraJson(const std::string& path) {
  internal::JsonFields f = internal::JsonFields::Load(path);
  return internal::CameraFromJson(f);
}

std::string CameraJson(const geo::PinholeCamera& c) {
  JsonWriter w(2);
  w.BeginObject()
      .Key("width_px")
      .Int(c.width_px)
      .Key("height_px")
      .Int(c.height_px)
      .Key("fx_px")
      .Double(c.fx_px, 17)
      .Key("fy_px")
      .Double(c.fy_px, 17)
      .Key("cx_px")
      .Double(c.cx_px, 17)
      .Key("cy_px")
      .Double(c.cy_px, 17)
      .Key("mount")
      .String("nadir")
      .EndObject();
  return w.str() + "\n";
}

}  // namespace survey::flight
