#include "survey/eval/vector_io.h"

#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <memory>

#include "survey/raster/georef.h"
#include "survey/raster/vector.h"
#include "survey/util/error.h"

namespace survey::eval {
namespace {

bool IsWgs84(const OGRSpatialReference& srs) {
  OGRSpatialReference wgs84;
  wgs84.SetWellKnownGeogCS("WGS84");
  const char* options[] = {"IGNORE_DATA_AXIS_TO_SRS_AXIS_MAPPING=YES",
                           "CRITERION=EQUIVALENT_EXCEPT_AXIS_ORDER_GEOGCRS",
                           nullptr};
  return srs.IsSame(&wgs84, options) != 0;
}

struct FeatureContext {
  const std::string& path;
  GIntBig fid;
  const raster::CrsTransform* to_wgs84;  // null: already WGS84
};

LonLat ToLonLat(const FeatureContext& ctx, double x, double y) {
  if (ctx.to_wgs84) {
    try {
      ctx.to_wgs84->Transform(&x, &y);
    } catch (const Error& e) {
      throw InputError(StrCat(ctx.path, ": feature ", ctx.fid, ": ", e.what()));
    }
  }
  if (!(std::abs(x) <= 180.0 && std::abs(y) <= 90.0)) {
    throw InputError(StrCat(ctx.path,
                            ": feature ",
                            ctx.fid,
                            ": coordinate (",
                            x,
                            ", ",
                            y,
                            ") is not a longitude/latitude"));
  }
  return {x, y};
}

// Appends the lines and points of `g`; returns false for other types.
bool Collect(const OGRGeometry* g,
             const FeatureContext& ctx,
             const JunctionRecord& attributes,
             VectorFeatures* out) {
  switch (wkbFlatten(g->getGeometryType())) {
    case wkbPoint: {
      const OGRPoint* p = g->toPoint();
      if (p->IsEmpty()) return true;
      JunctionRecord r = attributes;
      r.lonlat_deg = ToLonLat(ctx, p->getX(), p->getY());
      out->points.push_back(std::move(r));
      out->point_fids.push_back(ctx.fid);
      return true;
    }
    case wkbLineString: {
      const OGRLineString* l = g->toLineString();
      std::vector<LonLat> line;
      for (int i = 0; i < l->getNumPoints(); ++i)
        line.push_back(ToLonLat(ctx, l->getX(i), l->getY(i)));
      if (!line.empty()) {
        out->lines.push_back(std::move(line));
        out->line_fids.push_back(ctx.fid);
      }
      return true;
    }
    case wkbMultiPoint:
    case wkbMultiLineString:
    case wkbGeometryCollection: {
      const OGRGeometryCollection* c = g->toGeometryCollection();
      bool any = false;
      for (int i = 0; i < c->getNumGeometries(); ++i) {
        any = Collect(c->getGeometryRef(i), ctx, attributes, out) || any;
      }
      return any;
    }
    default:
      return false;
  }
}

std::string Describe(const std::string& path, GIntBig fid, const char* field) {
  return StrCat(path, ": feature ", fid, ": property ", field);
}

int ReadBranchCount(const std::string& path, OGRFeature& f, int index) {
  const OGRFieldType type = f.GetFieldDefnRef(index)->GetType();
  std::vector<double> v;
  if (type == OFTInteger || type == OFTInteger64) {
    // As a double: 1e11 stays out of range rather than wrapping in an int.
    v = {static_cast<double>(f.GetFieldAsInteger64(index))};
  } else if (type == OFTReal) {
    v = {f.GetFieldAsDouble(index)};
  } else {
    try {
      v = ParseNumberList(f.GetFieldAsString(index));
    } catch (const InputError&) {
      v.clear();  // the message below names the file and the feature
    }
  }
  if (v.size() != 1 || v[0] < 0.0 || v[0] > 1000.0 || v[0] != std::floor(v[0])) {
    throw InputError(Describe(path, f.GetFID(), "n_branches") +
                     StrCat(" '", f.GetFieldAsString(index), "' is not a branch count"));
  }
  return static_cast<int>(v[0]);
}

std::vector<double> ReadAzimuths(const std::string& path, OGRFeature& f, int index) {
  std::vector<double> v;
  int count = 0;
  switch (f.GetFieldDefnRef(index)->GetType()) {
    case OFTRealList: {
      const double* d = f.GetFieldAsDoubleList(index, &count);
      v.assign(d, d + count);
      break;
    }
    case OFTIntegerList: {
      const int* d = f.GetFieldAsIntegerList(index, &count);
      v.assign(d, d + count);
      break;
    }
    case OFTInteger64List: {
      const GIntBig* d = f.GetFieldAsInteger64List(index, &count);
      for (int i = 0; i < count; ++i) v.push_back(static_cast<double>(d[i]));
      break;
    }
    case OFTInteger:
    case OFTInteger64:
    case OFTReal:
      v.push_back(f.GetFieldAsDouble(index));
      break;
    default:
      try {
        v = ParseNumberList(f.GetFieldAsString(index));
      } catch (const InputError& e) {
        throw InputError(Describe(path, f.GetFID(), "branch_azimuths_deg") + ": " + e.what());
      }
  }
  for (double a : v) {
    if (!std::isfinite(a)) {
      throw InputError(Describe(path, f.GetFID(), "branch_azimuths_deg") + " is not finite");
    }
  }
  return v;
}

}  // namespace

std::vector<double> ParseNumberList(const std::string& text) {
  std::string s = text;
  // Strip one pair of brackets around the list.
  size_t b = s.find_first_not_of(" \t\r\n");
  size_t e = s.find_last_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  s = s.substr(b, e - b + 1);
  if (s.front() == '[') {
    if (s.back() != ']') throw InputError(StrCat("'", text, "' is not a list of numbers"));
    s = s.substr(1, s.size() - 2);
  }
  std::vector<double> values;
  const char* p = s.c_str();
  bool expect_value = true;  // after a comma a value must follow
  while (true) {
    while (std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (*p == '\0') break;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p) throw InputError(StrCat("'", text, "' is not a list of numbers"));
    values.push_back(v);
    p = end;
    while (std::isspace(static_cast<unsigned char>(*p))) ++p;
    expect_value = false;
    if (*p == ',') {
      ++p;
      expect_value = true;
    }
  }
  if (expect_value && !values.empty()) {
    throw InputError(StrCat("'", text, "' is not a list of numbers"));
  }
  return values;
}

VectorFeatures ReadVectorFeatures(const std::string& path) {
  const raster::VectorDataset ds = raster::OpenVectorFile(path);

  VectorFeatures out;
  for (OGRLayer* layer : ds->GetLayers()) {
    std::unique_ptr<raster::CrsTransform> to_wgs84;
    const OGRSpatialReference* srs = layer->GetSpatialRef();
    if (srs != nullptr && !IsWgs84(*srs)) {
      try {
        to_wgs84 = raster::TransformFromLayer(*layer, raster::Wgs84Wkt());
      } catch (const InputError& e) {
        throw InputError(StrCat(path, ": layer ", layer->GetName(), ": ", e.what()));
      }
    }
    OGRFeatureDefn* defn = layer->GetLayerDefn();
    const int n_index = defn->GetFieldIndex("n_branches");
    const int az_index = defn->GetFieldIndex("branch_azimuths_deg");
    layer->ResetReading();
    for (auto& feature : *layer) {
      const OGRGeometry* g = feature->GetGeometryRef();
      if (g == nullptr || g->IsEmpty()) {
        ++out.ignored_features;
        continue;
      }
      JunctionRecord attributes;
      if (n_index >= 0 && feature->IsFieldSetAndNotNull(n_index)) {
        attributes.n_branches = ReadBranchCount(path, *feature, n_index);
      }
      if (az_index >= 0 && feature->IsFieldSetAndNotNull(az_index)) {
        attributes.branch_azimuths_deg = ReadAzimuths(path, *feature, az_index);
      }
      const FeatureContext ctx{path, feature->GetFID(), to_wgs84.get()};
      if (!Collect(g, ctx, attributes, &out)) ++out.ignored_features;
    }
  }
  return out;
}

}  // namespace survey::eval
