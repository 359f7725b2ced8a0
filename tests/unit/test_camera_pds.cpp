// The real MER / MSL / Mars 2020 camera models of shared/data/cameras (camera/pds_model_io.hpp):
// every file parses and matches check_values.csv, the CAHV and CAHVOR round trips on the real
// models, the linearisation of the Spirit navcam against JPL's own linearised product, the
// sol-767 navcam stereo pair triangulated, and bad files reported with file and line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/camera/cahv_model.hpp"
#include "roverkit/camera/cahvor_model.hpp"
#include "roverkit/camera/pds_model_io.hpp"
#include "roverkit/camera/stereo_triangulation.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit_test_config.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;
using roverkit::InputError;
using roverkit::rad_to_deg;
using roverkit::camera::cahv_from_pds;
using roverkit::camera::CahvModel;
using roverkit::camera::cahvor_from_pds;
using roverkit::camera::CahvorModel;
using roverkit::camera::camera_model_from_pds;
using roverkit::camera::linearize_cahvor;
using roverkit::camera::LinearizeMethod;
using roverkit::camera::LinearizeOptions;
using roverkit::camera::parse_pds_camera_model;
using roverkit::camera::PdsCameraModel;
using roverkit::camera::read_pds_camera_model;
using roverkit::camera::triangulate;
using roverkit::testing::expect_input_error;
using roverkit::testing::read_file;

const fs::path kCameras = fs::path(ROVERKIT_SHARED_DATA_DIR) / "cameras";
const fs::path kModels = kCameras / "models";
const fs::path kLabels = kCameras / "labels";
const fs::path kPair = kCameras / "mer2_sol767_stereo_pair";
const std::string kEffb = (kModels / "2n292280938effb100p0703l0m1.cahvor.txt").string();
const std::string kRslb = (kModels / "2n292280938rslb100p0703l0m1.cahv.txt").string();
const std::string kPairLeft = (kPair / "cahvor_left_NAVCAM_LEFT.txt").string();
const std::string kPairRight = (kPair / "cahvor_right_NAVCAM_RIGHT.txt").string();

std::vector<fs::path> files_in(const fs::path& dir, const std::vector<std::string>& suffixes) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    for (const std::string& s : suffixes) {
      if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) {
        out.push_back(e.path());
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Vector2d> pixel_grid(int w, int h, int n = 33) {
  std::vector<Vector2d> px;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) px.emplace_back(-0.5 + w * i / (n - 1.0), -0.5 + h * j / (n - 1.0));
  }
  return px;
}

// The CAHV part of any model (CAHVORE included), built with the given numbers.
CahvModel cahv_part(const PdsCameraModel& m) {
  return CahvModel(1024, 1024, m.vector("C"), m.vector("A"), m.vector("H"), m.vector("V"));
}

double angle_deg(const Vector3d& a, const Vector3d& b) {
  return rad_to_deg(std::atan2(a.cross(b).norm(), a.dot(b)));
}

// ------------------------------------------------------------------------------ parsing

TEST(PdsModels, EveryModelFileParses) {
  const auto files = files_in(kModels, {".txt"});
  ASSERT_EQ(files.size(), 9u);
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.filename().string());
    const PdsCameraModel m = read_pds_camera_model(f.string());
    // The file name says the type: <product>.<model>.txt.
    const std::string stem = f.stem().string();
    std::string type = stem.substr(stem.rfind('.') + 1);
    std::transform(type.begin(), type.end(), type.begin(), ::toupper);
    EXPECT_EQ(m.model_type, type);
    const std::size_t n = type == "CAHV" ? 4 : type == "CAHVOR" ? 6 : 9;
    EXPECT_EQ(m.components.size(), n);
    EXPECT_EQ(m.file, f.string());
    const std::string fname = f.filename().string();
    const bool m20 = fname.rfind("NLF_", 0) == 0 || fname.rfind("NRF_", 0) == 0;
    if (m20) {
      EXPECT_EQ(m.width, 0);            // Mars 2020: no image size in the file (README's caution)
      EXPECT_EQ(m.model_type_line, 0);  // inferred from E
    } else {
      EXPECT_GT(m.width, 0);
      EXPECT_EQ(m.width, m.height);
      EXPECT_FALSE(m.reference_frame.empty());
    }
    if (type == "CAHVORE") {
      const InputError e = expect_input_error([&] { camera_model_from_pds(m, 1024, 1024); });
      EXPECT_NE(e.message().find("CAHVORE is not supported"), std::string::npos);
      EXPECT_EQ(e.file(), f.string());
      EXPECT_GT(e.line(), 0);
    } else {
      const auto model = camera_model_from_pds(m);
      EXPECT_EQ(model->kind(), type == "CAHV" ? "cahv" : "cahvor");
      EXPECT_EQ(model->width(), m.width);
    }
  }
}

TEST(PdsModels, LabelsGiveTheSameModelsAsTheModelFiles) {
  const auto labels = files_in(kLabels, {".lbl", ".LBL"});
  ASSERT_EQ(labels.size(), 7u);
  for (const fs::path& l : labels) {
    SCOPED_TRACE(l.filename().string());
    const std::string text = read_file(l);
    EXPECT_NE(text.find("\r\n"), std::string::npos);  // the labels keep their CRLF
    const PdsCameraModel m = parse_pds_camera_model(text, l.filename().string());
    // The model file of the same product.
    std::string product = l.filename().string();
    product = product.substr(0, product.find('.'));
    const auto matches = files_in(kModels, {".txt"});
    const auto it = std::find_if(matches.begin(), matches.end(), [&](const fs::path& p) {
      return p.filename().string().rfind(product + ".", 0) == 0;
    });
    ASSERT_NE(it, matches.end());
    const PdsCameraModel ref = read_pds_camera_model(it->string());
    EXPECT_EQ(m.model_type, ref.model_type);
    EXPECT_EQ(m.width, ref.width);  // OBJECT = IMAGE's LINE_SAMPLES, not the request groups'
    EXPECT_EQ(m.height, ref.height);
    EXPECT_EQ(m.reference_frame, ref.reference_frame);
    ASSERT_EQ(m.components.size(), ref.components.size());
    for (std::size_t i = 0; i < m.components.size(); ++i) {
      EXPECT_EQ(m.components[i].id, ref.components[i].id);
      EXPECT_EQ(m.components[i].values, ref.components[i].values);
    }
    // The group's line in the label (CRLF counted as one line end).
    std::istringstream in(text);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (line.find("GROUP") == 0 && line.find("GEOMETRIC_CAMERA_MODEL") != std::string::npos)
        break;
    }
    EXPECT_EQ(m.group_line, n);
    // The same text with LF line ends parses the same.
    std::string lf = text;
    lf.erase(std::remove(lf.begin(), lf.end(), '\r'), lf.end());
    const PdsCameraModel m_lf = parse_pds_camera_model(lf, "lf");
    EXPECT_EQ(m_lf.components.size(), m.components.size());
    EXPECT_EQ(m_lf.group_line, m.group_line);
  }
}

TEST(PdsModels, CheckValuesMatch) {
  // product -> model file; the sol-767 pair by its PRODUCT_ID.
  std::map<std::string, std::string> file_of;
  for (const fs::path& p : files_in(kModels, {".txt"})) {
    const std::string name = p.filename().string();
    file_of[name.substr(0, name.find('.'))] = p.string();
  }
  for (const std::string& f : {kPairLeft, kPairRight}) {
    file_of[read_pds_camera_model(f).product_id] = f;
  }
  std::ifstream csv(kCameras / "check_values.csv");
  std::string line;
  std::getline(csv, line);  // header
  int rows = 0;
  while (std::getline(csv, line)) {
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    ASSERT_GE(cells.size(), 8u) << line;
    SCOPED_TRACE(cells[0]);
    ASSERT_EQ(file_of.count(cells[0]), 1u);
    const PdsCameraModel m = read_pds_camera_model(file_of[cells[0]]);
    EXPECT_EQ(m.model_type, cells[2]);
    const CahvModel c = cahv_part(m);
    EXPECT_NEAR(c.hc(), std::stod(cells[4]), 1e-3);
    EXPECT_NEAR(c.vc(), std::stod(cells[5]), 1e-3);
    EXPECT_NEAR(c.hs(), std::stod(cells[6]), 1e-3);
    EXPECT_NEAR(c.vs(), std::stod(cells[7]), 1e-3);
    ++rows;
  }
  EXPECT_EQ(rows, 11);
}

TEST(PdsModels, TheSol767PairFiles) {
  const PdsCameraModel l = read_pds_camera_model(kPairLeft);
  EXPECT_EQ(l.product_id, "2N194463440EFFAPA0P0685L0M1");
  EXPECT_EQ(l.model_type, "CAHVOR");
  EXPECT_EQ(l.model_type_line, 2);
  EXPECT_EQ(l.reference_frame, "ROVER_FRAME");
  EXPECT_EQ(l.width, 0);  // no image size in these files: pass it
  const InputError e = expect_input_error([&] { cahvor_from_pds(l); });
  EXPECT_NE(e.message().find("image size unknown"), std::string::npos);
  const CahvorModel m = cahvor_from_pds(l, 1024, 1024);
  EXPECT_EQ(m.O(), Vector3d(0.156295, -0.929704, 0.3335));
  EXPECT_EQ(m.R(), Vector3d(0.019876, -0.014281, 0.020876));
  expect_input_error([&] { cahv_from_pds(l, 1024, 1024); });  // not a CAHV
}

// ---------------------------------------------------------------------------- round trips

TEST(PdsModels, RealModelsRoundTrip) {
  std::vector<std::pair<std::string, std::unique_ptr<roverkit::camera::CameraModel>>> models;
  for (const fs::path& p : files_in(kModels, {".cahv.txt", ".cahvor.txt"})) {
    models.emplace_back(p.filename().string(), camera_model_from_pds(read_pds_camera_model(p)));
  }
  for (const std::string& f : {kPairLeft, kPairRight}) {
    models.emplace_back(fs::path(f).filename().string(),
                        camera_model_from_pds(read_pds_camera_model(f), 1024, 1024));
  }
  ASSERT_EQ(models.size(), 7u);
  for (const auto& [name, model] : models) {
    SCOPED_TRACE(name);
    double worst = 0.0, worst_frame = 0.0;
    for (const Vector2d& px : pixel_grid(model->width(), model->height())) {
      Vector2d back;
      ASSERT_TRUE(model->project(model->ray(px) * 3.0, back));
      worst = std::max(worst, (back - px).norm());
      if (const auto* c = dynamic_cast<const CahvorModel*>(model.get())) {
        const auto r = c->ray_in_frame(px);
        ASSERT_TRUE(c->project_point(r.origin + 3.0 * r.direction, back));
      } else {
        const auto* v = dynamic_cast<const CahvModel*>(model.get());
        const auto r = v->ray_in_frame(px);
        ASSERT_TRUE(v->project_point(r.origin + 3.0 * r.direction, back));
      }
      worst_frame = std::max(worst_frame, (back - px).norm());
    }
    std::cout << "[          ] " << model->kind() << " " << name << ": project(ray) round trip "
              << worst << " px (optical frame), " << worst_frame << " px (rover frame), 33x33\n";
    EXPECT_LT(worst, 1e-9);  // the goal is 1e-3 px
    EXPECT_LT(worst_frame, 1e-9);
  }
}

// ------------------------------------------------------------------------- linearisation

TEST(PdsModels, LinearisingTheSpiritNavcam) {
  const CahvorModel effb = cahvor_from_pds(read_pds_camera_model(kEffb));
  const CahvModel jpl = cahv_from_pds(read_pds_camera_model(kRslb));
  const auto fit = linearize_cahvor(effb);
  LinearizeOptions o;
  o.method = LinearizeMethod::scale_focal;
  const auto simple = linearize_cahvor(effb, o);
  o.method = LinearizeMethod::fit;
  o.keep_centre = true;
  const auto kept = linearize_cahvor(effb, o);
  const CahvModel& ours = fit.cahv;
  std::cout << "[          ] Spirit navcam 2n292280938effb CAHVOR -> CAHV (20x20 grid, 1 m and "
               "10 m):\n"
            << "[          ]   fit: RMS " << fit.rms_px << " px, max " << fit.max_px << " px, "
            << fit.iterations << " LM iterations, C moved " << fit.centre_shift_m * 1e3 << " mm\n"
            << "[          ]   fit with C kept: RMS " << kept.rms_px << " px, max " << kept.max_px
            << " px\n"
            << "[          ]   hs,vs * (1 + r0): RMS " << simple.rms_px << " px, max "
            << simple.max_px << " px\n"
            << "[          ]   ours hc " << ours.hc() << " vc " << ours.vc() << " hs " << ours.hs()
            << " vs " << ours.vs() << "\n"
            << "[          ]   JPL's 2n292280938rslb (cahv_fov=min): hc " << jpl.hc() << " vc "
            << jpl.vc() << " hs " << jpl.hs() << " vs " << jpl.vs() << "\n"
            << "[          ]   |C - C_jpl| " << (ours.C() - jpl.C()).norm() * 1e3
            << " mm, angle(A, A_jpl) " << angle_deg(ours.A(), jpl.A()) << " deg, angle(A_jpl, O) "
            << angle_deg(jpl.A(), effb.O()) << " deg, angle(A, O) " << angle_deg(ours.A(), effb.O())
            << " deg\n";
  EXPECT_TRUE(fit.converged);
  EXPECT_LT(fit.rms_px, simple.rms_px);
  EXPECT_LT(fit.rms_px, 1.0);  // the navcam's distortion is mild
  // Same camera: the centres agree, and JPL's linearised image sees the same scene (its
  // principal point is re-centred, its scale set for the smaller field: not asserted).
  EXPECT_LT((ours.C() - jpl.C()).norm(), 0.01);
  EXPECT_LT(angle_deg(ours.A(), jpl.A()), 5.0);
  EXPECT_NEAR(ours.hs() / jpl.hs(), 1.0, 0.05);
  // The pixels where our CAHV and JPL's see the same ray: a mostly constant shift.
  double mean_dx = 0, mean_dy = 0, n = 0;
  for (const Vector2d& px : pixel_grid(1024, 1024, 5)) {
    Vector2d q;
    ASSERT_TRUE(
        jpl.project_point(ours.ray_in_frame(px).origin + 5.0 * ours.ray_in_frame(px).direction, q));
    mean_dx += q.x() - px.x();
    mean_dy += q.y() - px.y();
    ++n;
  }
  mean_dx /= n;
  mean_dy /= n;
  double spread = 0.0;
  for (const Vector2d& px : pixel_grid(1024, 1024, 5)) {
    Vector2d q;
    ASSERT_TRUE(jpl.project_point(ours.C() + 5.0 * ours.ray_in_frame(px).direction, q));
    spread = std::max(spread, (q - px - Vector2d(mean_dx, mean_dy)).norm());
  }
  std::cout << "[          ]   the same ray in JPL's image: mean shift (" << mean_dx << ", "
            << mean_dy << ") px, at most " << spread << " px from it (scale, rotation)\n";
  // Both are (nearly) skew-free: each has a pinhole equivalent.
  const auto jpl_pinhole = roverkit::camera::pinhole_from_cahv(jpl, 1.0);
  const auto our_pinhole = roverkit::camera::pinhole_from_cahv(ours, 1.0);
  std::cout << "[          ]   skew: JPL's " << jpl_pinhole.skew_px << " px (dropping it moves "
            << jpl_pinhole.max_skew_error_px << " px), ours " << our_pinhole.skew_px << " px ("
            << our_pinhole.max_skew_error_px << " px); angle(H', V') - 90: JPL's "
            << 90.0 - rad_to_deg(std::acos(jpl.axes_cosine())) << " deg, ours "
            << 90.0 - rad_to_deg(std::acos(ours.axes_cosine())) << " deg\n";
  // The linearised CAHV round-trips exactly.
  double worst = 0.0;
  for (const Vector2d& px : pixel_grid(1024, 1024)) {
    Vector2d back;
    ASSERT_TRUE(ours.project(ours.ray(px) * 2.0, back));
    worst = std::max(worst, (back - px).norm());
  }
  std::cout << "[          ]   linearised CAHV round trip " << worst << " px\n";
  EXPECT_LT(worst, 1e-9);
}

// ------------------------------------------------------------------------- triangulation

TEST(PdsModels, TriangulatingWithTheSol767NavcamPair) {
  const CahvorModel l = cahvor_from_pds(read_pds_camera_model(kPairLeft), 1024, 1024);
  const CahvorModel r = cahvor_from_pds(read_pds_camera_model(kPairRight), 1024, 1024);
  const double baseline = (l.C() - r.C()).norm();
  const double axes = angle_deg(l.A(), r.A());
  std::cout << "[          ] sol-767 navcams: baseline " << baseline << " m, axes " << axes
            << " deg apart\n";
  EXPECT_NEAR(baseline, 0.2003, 5e-5);
  EXPECT_NEAR(axes, 2.2, 0.1);
  const Vector3d axis = (l.A().normalized() + r.A().normalized()).normalized();
  const Vector3d mid = 0.5 * (l.C() + r.C());
  double worst = 0.0;
  for (const Vector3d& offset :
       {Vector3d(0, 0, 0), Vector3d(0.3, -0.2, 0.1), Vector3d(-0.4, 0.3, -0.25)}) {
    const Vector3d P = mid + 3.0 * axis + offset;  // rover frame
    Vector2d pl, pr;
    ASSERT_TRUE(l.project_point(P, pl));
    ASSERT_TRUE(r.project_point(P, pr));
    EXPECT_TRUE(l.in_image(pl) && r.in_image(pr));
    const auto t = triangulate(l, l.T_frame_camera(), pl, r, r.T_frame_camera(), pr);
    ASSERT_TRUE(t.valid);
    EXPECT_TRUE(t.consistent);
    const double err = (t.point - P).norm();
    worst = std::max(worst, err);
    if (offset.isZero()) {
      std::cout << "[          ] point 3 m along the mean axis: pixels L " << pl.transpose()
                << ", R " << pr.transpose() << "; triangulated " << err << " m off, miss "
                << t.miss_distance_m << " m, depth sigma (0.3 px) "
                << std::sqrt((t.covariance * axis).dot(axis)) << " m\n";
    }
  }
  EXPECT_LT(worst, 1e-6);  // the goal is 1 mm
}

// ---------------------------------------------------------------------------- bad input

// Line (1-based) of the first line containing `needle`.
int line_of(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find(needle) != std::string::npos) return n;
  }
  return 0;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(PdsModels, BadFilesNameTheFileAndLine) {
  const std::string good = read_file(kEffb);
  const int group = line_of(good, "GROUP ");
  const struct {
    const char* what;
    std::string text;
    int line;
    const char* message;
  } cases[] = {
      {"missing component",
       replaced(good, "  MODEL_COMPONENT_5               = (-0.61985,0.672629,0.404174)\n", ""),
       group, "missing component O (MODEL_COMPONENT_5)"},
      {"non-numeric value", replaced(good, "(-1075.03,-654.572,220.543)", "(-1075.03,abc,220.543)"),
       line_of(good, "MODEL_COMPONENT_3"), "'abc' is not a number"},
      {"zero-length A", replaced(good, "(-0.69585,0.571462,0.435)", "(0,0,0)"),
       line_of(good, "MODEL_COMPONENT_2"), "A has zero length"},
      {"unknown MODEL_TYPE", replaced(good, "= CAHVOR\n", "= CAHVXR\n"),
       line_of(good, "MODEL_TYPE"), "unknown MODEL_TYPE 'CAHVXR'"},
      {"two numbers", replaced(good, "(50.6594,-19.3653,1294.76)", "(50.6594,-19.3653)"),
       line_of(good, "MODEL_COMPONENT_4"), "must have 3 numbers, got 2"},
      {"NaN", replaced(good, "(50.6594,-19.3653,1294.76)", "(50.6594,NaN,1294.76)"),
       line_of(good, "MODEL_COMPONENT_4"), "'NaN' is not finite"},
      {"unterminated list", replaced(good, "(0.019876,-0.014281,0.020876)", "(0.019876,-0.014281"),
       line_of(good, "MODEL_COMPONENT_6"), "expected ',' or ')'"},
      {"a CAHV with O", replaced(good, "= CAHVOR\n", "= CAHV\n"),
       line_of(good, "MODEL_COMPONENT_5"), "a CAHV model has no component O"},
      {"unclosed group", replaced(good, "END_GROUP", "FILTER_NAME_2"), 0, "never closed"},
      {"no model", "PDS_VERSION_ID = PDS3\nEND\n", 0, "no camera model"},
      {"no '='", replaced(good, "FILTER_NAME                     = NONE", "FILTER_NAME NONE"),
       line_of(good, "FILTER_NAME"), "expected '='"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const InputError e = expect_input_error(
        [&] { camera_model_from_pds(parse_pds_camera_model(c.text, "bad.cahvor.txt")); });
    EXPECT_EQ(e.file(), "bad.cahvor.txt");
    if (c.line > 0) {
      EXPECT_EQ(e.line(), c.line) << e.describe();
    }
    EXPECT_NE(e.message().find(c.message), std::string::npos) << e.describe();
  }
  // The CAHVORE refusal names the MODEL_TYPE line.
  const std::string hazcam = (kModels / "1f581291004ednd2fcp1121r0m1.cahvore.txt").string();
  const InputError e =
      expect_input_error([&] { camera_model_from_pds(read_pds_camera_model(hazcam)); });
  EXPECT_EQ(e.line(), line_of(read_file(hazcam), "MODEL_TYPE"));
  EXPECT_NE(e.describe().find(hazcam), std::string::npos);
  // A missing file.
  const InputError missing =
      expect_input_error([&] { read_pds_camera_model((kModels / "nosuch.txt").string()); });
  EXPECT_NE(missing.describe().find("nosuch.txt"), std::string::npos);
}

TEST(PdsModels, TruncatedFilesFailCleanly) {
  // Every prefix of a model file, and of a label every 7 bytes: a model or an InputError with
  // the file name, nothing else.
  for (const std::string& path :
       {kEffb, (kLabels / "NRB_701384494RAD_F0933408NCAM00200M1.LBL").string()}) {
    const std::string text = read_file(path);
    const std::size_t step = text.size() > 5000 ? 7 : 1;
    int parsed = 0;
    for (std::size_t n = 0; n < text.size(); n += step) {
      try {
        const PdsCameraModel m = parse_pds_camera_model(text.substr(0, n), "cut");
        camera_model_from_pds(m, 1024, 1024);
        ++parsed;
      } catch (const InputError& e) {
        EXPECT_EQ(e.file(), "cut");
      }
    }
    EXPECT_GT(parsed, 0) << path;
  }
}

}  // namespace
