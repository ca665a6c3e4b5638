#include "survey/classify/evaluation.h"

#include <cmath>
#include <limits>

#include "survey/util/error.h"
#include "survey/util/json_writer.h"

namespace survey::classify {
namespace {

double Ratio(int64_t a, int64_t b) {
  return b > 0 ? static_cast<double>(a) / static_cast<double>(b)
               : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

ClassificationReport EvaluateClassification(const cv::Mat& predicted, const cv::Mat& truth) {
  SURVEY_CHECK(predicted.size() == truth.size() && predicted.type() == CV_8UC1 &&
               truth.type() == CV_8UC1)
      << "predicted and truth label rasters differ in size or type";
  ClassificationReport r;
  for (int y = 0; y < truth.rows; ++y) {
    const uint8_t* t = truth.ptr<uint8_t>(y);
    const uint8_t* p = predicted.ptr<uint8_t>(y);
    for (int x = 0; x < truth.cols; ++x) {
      const ClassCode tc = TrainingClassOf(t[x]);
      if (tc == kNodata || p[x] == kNodata) continue;
      int col = kNumClasses;  // unclassified or unknown
      if (p[x] >= kRoad && p[x] <= kBackground) col = p[x] - 1;
      ++r.confusion[tc - 1][col];
    }
  }
  int64_t correct = 0;
  for (int k = 0; k < kNumClasses; ++k) {
    ClassScore& s = r.scores[k];
    for (int c = 0; c <= kNumClasses; ++c) {
      r.evaluated_pixels += r.confusion[k][c];
      if (c == k) {
        s.tp = r.confusion[k][c];
      } else {
        s.fn += r.confusion[k][c];
      }
    }
    for (int t = 0; t < kNumClasses; ++t) {
      if (t != k) s.fp += r.confusion[t][k];
    }
    correct += s.tp;
    s.precision = Ratio(s.tp, s.tp + s.fp);
    s.recall = Ratio(s.tp, s.tp + s.fn);
    s.iou = Ratio(s.tp, s.tp + s.fp + s.fn);
  }
  r.overall_accuracy = Ratio(correct, r.evaluated_pixels);
  return r;
}

std::string ClassificationReport::ToJson(int indent) const {
  JsonWriter w(indent);
  w.BeginObject();
  w.Key("evaluated_pixels").Int(evaluated_pixels);
  w.Key("overall_accuracy").Double(overall_accuracy, 6);
  w.Key("classes").BeginObject();
  for (int k = 0; k < kNumClasses; ++k) {
    const ClassScore& s = scores[k];
    w.Key(ClassName(kClasses[k])).BeginObject();
    w.Key("truth_pixels").Int(s.tp + s.fn);
    w.Key("precision").Double(s.precision, 6);
    w.Key("recall").Double(s.recall, 6);
    w.Key("iou").Double(s.iou, 6);
    w.EndObject();
  }
  w.EndObject();
  w.Key("confusion").BeginObject();
  w.Key("rows").String("truth: road, greenery, water, background");
  w.Key("columns").String("predicted: road, greenery, water, background, unclassified");
  w.Key("counts").BeginArray();
  for (int k = 0; k < kNumClasses; ++k) {
    std::vector<double> row(confusion[k].begin(), confusion[k].end());
    w.DoubleArray(row, 15);
  }
  w.EndArray();
  w.EndObject();
  w.EndObject();
  return w.str();
}

}  // namespace survey::classify
