// A thin RAII layer over the HDF5 C API: files, nested groups, typed
// datasets, string attributes. HDF5's own error printing is silenced; every
// failure throws Error naming the file and the object path.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace sceneglue {

// Owns one HDF5 identifier and closes it with the matching H5*close.
class H5Handle {
 public:
  H5Handle() = default;
  explicit H5Handle(hid_t id) : id_(id) {}
  ~H5Handle();
  H5Handle(H5Handle&& other) noexcept : id_(other.id_) { other.id_ = H5I_INVALID_HID; }
  H5Handle& operator=(H5Handle&& other) noexcept;
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = H5I_INVALID_HID;
};

// kInMemory: a new file that lives in memory only (HDF5's core driver; the
// path only names it in messages): fuzzing and tests of the readers.
enum class H5Mode { kReadOnly, kReadWrite, kCreate /* truncates */, kInMemory };

class H5File {
 public:
  H5File(const std::string& path, H5Mode mode);
  const std::string& Path() const { return path_; }
  hid_t id() const { return file_.get(); }
  void Flush();

  // True when every component of the slash-separated `path` exists.
  bool Exists(const std::string& path) const;
  // Paths of the groups (relative to the root, no leading '/') that directly
  // contain a dataset named `marker`, in HDF5 visit order, then the external
  // links (a merged index links whole items).
  std::vector<std::string> GroupsContaining(const std::string& marker) const;

  // Creates the group (and its parents) unless it exists.
  void CreateGroups(const std::string& path);

  // Datasets under `group` (created as needed). Shapes are row-major.
  void WriteFloat(const std::string& group, const std::string& name, const std::vector<hsize_t>& shape,
                  const float* data);
  void WriteInt32(const std::string& group, const std::string& name, const std::vector<hsize_t>& shape,
                  const int32_t* data);
  void WriteInt64(const std::string& group, const std::string& name, const std::vector<hsize_t>& shape,
                  const int64_t* data);
  void WriteStringAttribute(const std::string& path, const std::string& name, const std::string& value);

  // Reads any numeric dataset (float16/32/64, any integer) converted to the
  // requested type; `shape` receives the dataset's dimensions.
  std::vector<float> ReadFloat(const std::string& path, std::vector<hsize_t>* shape) const;
  std::vector<int64_t> ReadInt64(const std::string& path, std::vector<hsize_t>* shape) const;
  // True when `path` is a dataset of an integer type.
  bool IsIntegerDataset(const std::string& path) const;
  // "" when the attribute does not exist.
  std::string ReadStringAttribute(const std::string& path, const std::string& name) const;

  // Copies the object at `path` (a group with everything below it) from
  // `source` into this file at the same path, creating parent groups.
  void CopyFrom(const H5File& source, const std::string& path);

  // An external link at `path` (parents created) to `target_path` in the file
  // `target_file` (relative names resolve beside this file). Reading through
  // it is transparent; nothing is copied.
  void CreateExternalLink(const std::string& path, const std::string& target_file, const std::string& target_path);
  // Paths of the external links in this file, in HDF5 visit order.
  std::vector<std::string> ExternalLinks() const;

 private:
  void Write(const std::string& group, const std::string& name, const std::vector<hsize_t>& shape, hid_t file_type,
             hid_t memory_type, const void* data);
  std::string path_;
  H5Handle file_;
};

// An IEEE half-precision file type (HLoc's as_half files store fp16), for tests
// and writers that want compact files. The caller owns the returned type.
H5Handle MakeFloat16Type();

}  // namespace sceneglue
