// Readers and writers for the measurement set (docs/formats.md §2) and pose files (§3): the
// estimates file and truth.csv share the header k,robot,x,y,z,qw,qx,qy,qz.
//
// Readers reject, as InputError "FILE:LINE: what": a missing file, a wrong header, a non-number,
// NaN or inf, a quaternion or bearing whose norm is off 1 by more than 1e-6 (then normalised),
// a negative distance, an unknown type, a cell filled that the row's type does not use, a robot
// not in initial.csv, a step out of order, a duplicate row, and a robot missing an inter-time
// row at some step. Writers write each file atomically.
#pragma once

#include <filesystem>

#include "estimate/graph/measurement_set.h"

namespace mrloc {

class CsvReader;

// Tolerance on ‖q‖ and ‖τ‖ before normalisation.
inline constexpr double kUnitNormTolerance = 1e-6;

// Reads DIR/{initial,inter_time,inter_robot}.csv and, when present, landmarks.csv with
// inter_landmark.csv (formats.md §2), truth.csv and meta.yaml. A landmark row names a landmark of
// landmarks.csv and is of a point type (position, bearing, distance).
MeasurementSet ReadMeasurementSet(const std::filesystem::path& dir);
// Writes every part of `set` that is present into `dir` (created if missing).
void WriteMeasurementSet(const std::filesystem::path& dir, const MeasurementSet& set);

// Writes `set` as the directory `dir` atomically: into `dir.tmp.PID`, then renamed over `dir`,
// so a reader or a resumed study sees the whole set or none of it.
void WriteMeasurementSetAtomic(const std::filesystem::path& dir, const MeasurementSet& set);

// Reads an estimates file or truth.csv. Rows must be in non-decreasing k with no duplicate
// (k, robot).
// With `cov`, also the covariance columns (formats.md §3), where the file has them.
PoseTable ReadPoseTable(const std::filesystem::path& path, CovarianceTable* cov = nullptr);
// Writes `poses` sorted by (k, robot), quaternions with qw >= 0.
// With covariances for every row, the 21 covariance columns too (formats.md §3).
void WritePoseTable(const std::filesystem::path& path, const PoseTable& poses, const CovarianceTable& cov = {});
std::string FormatPoseTable(const PoseTable& poses, const CovarianceTable& cov = {});
// "x,y,z,qw,qx,qy,qz" of T (round-trip digits, qw >= 0), no newline.
std::string FormatPoseCells(const SE3& T);

// landmarks.csv (landmark,x,y,z); a duplicate landmark is an InputError at its line.
std::map<int, Vec3> ReadLandmarkMap(const std::filesystem::path& path);

// The pose x,y,z,qw,qx,qy,qz in cells col..col+6 of the current row, with the readers' check of
// the quaternion's norm.
SE3 ReadPoseCells(const CsvReader& r, std::size_t col);

// The type (cell 3) and the measurement cells (4..11: x,y,z,qw,qx,qy,qz,d) of the current row of a
// file laid out as inter_robot.csv (relative.csv, landmark_relative.csv), with the readers'
// checks: a known type, unit quaternions and bearings, d >= 0, unused cells empty.
Measurement ReadMeasurementCells(const CsvReader& r);

// The inter_robot.csv text for `rows` (exposed for tests and tools).
std::string FormatInterRobot(const std::vector<InterRobotRow>& rows);
// landmarks.csv (landmark,x,y,z) and inter_landmark.csv texts.
std::string FormatLandmarks(const std::map<int, Vec3>& landmarks);
std::string FormatInterLandmark(const std::vector<LandmarkRow>& rows);

}  // namespace mrloc
