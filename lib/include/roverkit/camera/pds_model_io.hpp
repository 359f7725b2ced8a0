#pragma once
/// @file Reading the camera models of PDS products (MER, MSL, Mars 2020) from text:
///
///  * a full PDS3 label (attached or detached, CRLF or LF): the model is its
///    `GROUP = GEOMETRIC_CAMERA_MODEL` (MSL: `GEOMETRIC_CAMERA_MODEL_PARMS`) with MODEL_TYPE,
///    MODEL_COMPONENT_ID and MODEL_COMPONENT_1..n; the image size is LINES / LINE_SAMPLES of
///    `OBJECT = IMAGE`;
///  * that group alone (shared/data/cameras/models/*.txt), optionally after `#` header lines; a
///    header "image <W> samples x <H> lines" gives the image size;
///  * plain statements `C = (x,y,z)`, `A = ...`, ..., `O`, `R`, `E`, `MTYPE`, `MPARM`, with an
///    optional MODEL_TYPE and other `KEY = value` statements, several to a line
///    (the sol-767 pair's cahvor_*.txt, the M20 models).
///
/// The syntax read is PDS ODL's: `KEY = value` statements in any layout, values scalar,
/// "quoted" (may span lines), or (lists) / {sets} (may span and nest), `<units>` ignored,
/// `/* comments */`, `END` ends the label. Components without MODEL_COMPONENT_ID take the
/// standard order C, A, H, V, O, R, E, T, P (T = MTYPE, P = MPARM), and so do components past
/// the end of a MODEL_COMPONENT_ID list in that order (MSL lists C..E, then gives T and P as
/// components 8 and 9). Without MODEL_TYPE the type follows from the components present.
///
/// Every error is an InputError naming the file and the line: a syntax error, a missing or
/// duplicated component, a non-numeric value, a wrong count of numbers, an unknown MODEL_TYPE,
/// a zero-length A or O (on building the model), no camera model at all.

#include <memory>
#include <string>
#include <vector>

#include "roverkit/camera/cahv_model.hpp"
#include "roverkit/camera/cahvor_model.hpp"
#include "roverkit/camera/camera_model.hpp"

namespace roverkit::camera {

/// One model component as read.
struct PdsComponent {
  std::string id;              ///< "C", "A", "H", "V", "O", "R", "E", "T" or "P"
  std::vector<double> values;  ///< 3 numbers; T and P: 1
  int line = 0;                ///< line of its statement (1-based)
};

/// A camera model as the file gives it.
struct PdsCameraModel {
  std::string file;             ///< the name used in messages
  std::string model_type;       ///< "CAHV", "CAHVOR" or "CAHVORE"
  int model_type_line = 0;      ///< 0 when inferred from the components
  int group_line = 0;           ///< line of the GROUP statement, or of the first component
  std::string product_id;       ///< PRODUCT_ID when given (empty otherwise)
  std::string reference_frame;  ///< REFERENCE_COORD_SYSTEM_NAME ("ROVER_FRAME", ...) or empty
  int width = 0;                ///< image size [px] from the file; 0 when it gives none
  int height = 0;
  std::vector<PdsComponent> components;  ///< in file order

  /// The component with this id, or nullptr.
  const PdsComponent* find(const std::string& id) const;
  /// The three numbers of a component as a vector (InputError at group_line when absent).
  Eigen::Vector3d vector(const std::string& id) const;
};

/// Parses model text; `name` is the file name used in messages.
PdsCameraModel parse_pds_camera_model(const std::string& text, const std::string& name);
/// Reads a model file (`-` reads standard input).
PdsCameraModel read_pds_camera_model(const std::string& path);

/// The camera model (CahvModel or CahvorModel, in the label's reference frame). Non-zero width
/// and height override the file's image size; an InputError when neither gives one. CAHVORE is
/// parsed but rejected here: InputError "CAHVORE is not supported", at the MODEL_TYPE line.
std::unique_ptr<CameraModel> camera_model_from_pds(const PdsCameraModel& model, int width = 0,
                                                   int height = 0);
/// The same for a model that must be CAHV (InputError otherwise).
CahvModel cahv_from_pds(const PdsCameraModel& model, int width = 0, int height = 0);
/// The same for a model that must be CAHVOR (InputError otherwise).
CahvorModel cahvor_from_pds(const PdsCameraModel& model, int width = 0, int height = 0);

}  // namespace roverkit::camera
