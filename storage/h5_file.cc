#include "storage/h5_file.h"

#include "util/input_limits.h"

#include <cerrno>
#include <cstring>
#include <functional>

#include "util/error.h"

namespace sceneglue {
namespace {

// HDF5 closes the files still open at exit. A file whose flush failed (a
// full disk) stays open after H5Fclose fails, and that second close crashes
// inside HDF5 (SIGSEGV in H5F__close_cb). Our handles close every file they
// open, so the exit-time pass is not needed; it must be disabled before the
// library initialises, hence a static initialiser.
const bool kHdf5AtExitDisabled = [] {
  H5dont_atexit();
  return true;
}();

// Silence HDF5's stack printing once per process: our errors carry context.
void SilenceHdf5Errors() {
  static const bool silenced = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)silenced;
}

// Worker files kept open behind a merged index's links.
constexpr unsigned kExternalFileCacheSize = 64;

std::string Join(const std::string& group, const std::string& name) {
  return group.empty() ? name : group + "/" + name;
}

H5Handle IntermediateGroupLinkProperties() {
  H5Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return lcpl;
}

}  // namespace

H5Handle::~H5Handle() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE:
      H5Fclose(id_);
      break;
    case H5I_GROUP:
      H5Gclose(id_);
      break;
    case H5I_DATASET:
      H5Dclose(id_);
      break;
    case H5I_DATASPACE:
      H5Sclose(id_);
      break;
    case H5I_DATATYPE:
      H5Tclose(id_);
      break;
    case H5I_ATTR:
      H5Aclose(id_);
      break;
    case H5I_GENPROP_LST:
      H5Pclose(id_);
      break;
    default:
      H5Oclose(id_);
      break;
  }
}

H5Handle& H5Handle::operator=(H5Handle&& other) noexcept {
  if (this != &other) {
    H5Handle discard(id_);
    id_ = other.id_;
    other.id_ = H5I_INVALID_HID;
  }
  return *this;
}

H5File::H5File(const std::string& path, H5Mode mode) : path_(path) {
  SilenceHdf5Errors();
  // Keep the files behind external links open (a merged index links
  // thousands of items into a few worker files).
  const H5Handle access(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_elink_file_cache_size(access.get(), kExternalFileCacheSize);
  hid_t id = H5I_INVALID_HID;
  switch (mode) {
    case H5Mode::kReadOnly:
      id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, access.get());
      break;
    case H5Mode::kReadWrite:
      id = H5Fopen(path.c_str(), H5F_ACC_RDWR, access.get());
      break;
    case H5Mode::kCreate:
      id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
      break;
    case H5Mode::kInMemory: {
      constexpr size_t kGrowBytes = 1 << 16;
      H5Pset_fapl_core(access.get(), kGrowBytes, /*backing_store=*/0);
      id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get());
      break;
    }
  }
  SG_CHECK(id >= 0, path, ": cannot ", mode == H5Mode::kReadOnly || mode == H5Mode::kReadWrite ? "open" : "create",
           " the HDF5 file (missing, not HDF5, corrupt, or locked by another process)");
  file_ = H5Handle(id);
}

void H5File::Flush() {
  errno = 0;
  const bool flushed = H5Fflush(file_.get(), H5F_SCOPE_GLOBAL) >= 0;
  // HDF5 reports no cause; errno still holds the failed write's (ENOSPC on a full disk).
  SG_CHECK(flushed, path_, ": flush failed", errno ? std::string(" (") + std::strerror(errno) + ")" : "");
}

bool H5File::Exists(const std::string& path) const {
  std::string prefix;
  size_t start = 0;
  while (start <= path.size()) {
    const size_t end = path.find('/', start);
    prefix = path.substr(0, end == std::string::npos ? path.size() : end);
    if (prefix.empty() || H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return true;
}

std::vector<std::string> H5File::GroupsContaining(const std::string& marker) const {
  // Links only (no object headers are read): a hard link named `marker`
  // marks its group; an external link is a linked item (a merged index).
  struct Visit {
    const std::string* marker;
    std::vector<std::string> groups, linked;
  } visit{&marker, {}, {}};
  auto callback = [](hid_t, const char* name, const H5L_info_t* info, void* data) -> herr_t {
    auto* v = static_cast<Visit*>(data);
    if (info->type == H5L_TYPE_EXTERNAL) {
      v->linked.push_back(name);
      return 0;
    }
    if (info->type != H5L_TYPE_HARD) return 0;
    const char* slash = std::strrchr(name, '/');
    const char* leaf = slash ? slash + 1 : name;
    if (*v->marker == leaf) v->groups.emplace_back(name, slash ? static_cast<size_t>(slash - name) : 0);
    return 0;
  };
  SG_CHECK(H5Lvisit(file_.get(), H5_INDEX_NAME, H5_ITER_NATIVE, callback, &visit) >= 0, path_,
           ": cannot list the file's contents");
  visit.groups.insert(visit.groups.end(), visit.linked.begin(), visit.linked.end());
  return visit.groups;
}

std::vector<std::string> H5File::ExternalLinks() const {
  std::vector<std::string> links;
  auto callback = [](hid_t, const char* name, const H5L_info_t* info, void* data) -> herr_t {
    if (info->type == H5L_TYPE_EXTERNAL) static_cast<std::vector<std::string>*>(data)->push_back(name);
    return 0;
  };
  SG_CHECK(H5Lvisit(file_.get(), H5_INDEX_NAME, H5_ITER_NATIVE, callback, &links) >= 0, path_,
           ": cannot list the file's links");
  return links;
}

void H5File::CreateExternalLink(const std::string& path, const std::string& target_file,
                                const std::string& target_path) {
  const H5Handle lcpl = IntermediateGroupLinkProperties();
  SG_CHECK(H5Lcreate_external(target_file.c_str(), target_path.c_str(), file_.get(), path.c_str(), lcpl.get(),
                              H5P_DEFAULT) >= 0,
           path_, ": cannot link '", path, "' to ", target_file, ":", target_path);
}

void H5File::CreateGroups(const std::string& path) {
  if (path.empty() || Exists(path)) return;
  const H5Handle lcpl = IntermediateGroupLinkProperties();
  const H5Handle group(H5Gcreate2(file_.get(), path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT));
  SG_CHECK(group.valid(), path_, ": cannot create group '", path, "'");
}

void H5File::Write(const std::string& group, const std::string& name, const std::vector<hsize_t>& shape,
                   hid_t file_type, hid_t memory_type, const void* data) {
  CreateGroups(group);
  const std::string path = Join(group, name);
  if (Exists(path)) {
    SG_CHECK(H5Ldelete(file_.get(), path.c_str(), H5P_DEFAULT) >= 0, path_, ": cannot replace '", path, "'");
  }
  const H5Handle space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr));
  const H5Handle dataset(
      H5Dcreate2(file_.get(), path.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  SG_CHECK(dataset.valid(), path_, ": cannot create dataset '", path, "'");
  hsize_t count = 1;
  for (hsize_t d : shape) count *= d;
  if (count > 0) {
    SG_CHECK(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0, path_,
             ": cannot write dataset '", path, "'");
  }
}

void H5File::WriteFloat(const std::string& group, const std::string& name, const std::vector<hsize_t>& shape,
                        const float* data) {
  Write(group, name, shape, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, data);
}
void H5File::WriteInt32(const std::string& group, const std::string& name, const std::vector<hsize_t>& shape,
                        const int32_t* data) {
  Write(group, name, shape, H5T_STD_I32LE, H5T_NATIVE_INT32, data);
}
void H5File::WriteInt64(const std::string& group, const std::string& name, const std::vector<hsize_t>& shape,
                        const int64_t* data) {
  Write(group, name, shape, H5T_STD_I64LE, H5T_NATIVE_INT64, data);
}

void H5File::WriteStringAttribute(const std::string& path, const std::string& name, const std::string& value) {
  const H5Handle object(H5Oopen(file_.get(), path.empty() ? "/" : path.c_str(), H5P_DEFAULT));
  SG_CHECK(object.valid(), path_, ": no object '", path, "' for attribute '", name, "'");
  if (H5Aexists(object.get(), name.c_str()) > 0) H5Adelete(object.get(), name.c_str());
  const H5Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), value.empty() ? 1 : value.size());
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  const H5Handle space(H5Screate(H5S_SCALAR));
  const H5Handle attribute(H5Acreate2(object.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT));
  SG_CHECK(attribute.valid() && H5Awrite(attribute.get(), type.get(), value.empty() ? "" : value.data()) >= 0, path_,
           ": cannot write attribute '", name, "' of '", path, "'");
}

namespace {

std::string ShapeString(const std::vector<hsize_t>& shape) {
  std::string text;
  for (size_t i = 0; i < shape.size(); ++i) text += (i ? " x " : "") + std::to_string(shape[i]);
  return text.empty() ? "scalar" : text;
}

template <typename T>
std::vector<T> ReadNumeric(hid_t file, const std::string& file_path, const std::string& path, hid_t memory_type,
                           std::vector<hsize_t>* shape) {
  const H5Handle dataset(H5Dopen2(file, path.c_str(), H5P_DEFAULT));
  SG_CHECK(dataset.valid(), file_path, ": no dataset '", path, "'");
  const H5Handle type(H5Dget_type(dataset.get()));
  const H5T_class_t type_class = H5Tget_class(type.get());
  SG_CHECK(type_class == H5T_FLOAT || type_class == H5T_INTEGER, file_path, ": dataset '", path, "' is not numeric");
  const H5Handle space(H5Dget_space(dataset.get()));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  SG_CHECK(rank >= 0, file_path, ": dataset '", path, "' has an unreadable shape");
  shape->assign(rank, 0);
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), shape->data(), nullptr);
  // The shape comes from the file: bound it before allocating.
  const uint64_t max_count = static_cast<uint64_t>(GetInputLimits().max_dataset_bytes) / sizeof(T);
  hsize_t count = 1;
  for (hsize_t d : *shape) {
    SG_CHECK(d == 0 || count <= max_count / d, file_path, ": dataset '", path, "' declares ", ShapeString(*shape),
             " elements, above the limit of ", GetInputLimits().max_dataset_bytes,
             " bytes (raise it with --max-dataset-bytes)");
    count *= d;
  }
  std::vector<T> values(count);
  if (count > 0) {
    SG_CHECK(H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0, file_path,
             ": cannot read dataset '", path, "'");
  }
  return values;
}

}  // namespace

std::vector<float> H5File::ReadFloat(const std::string& path, std::vector<hsize_t>* shape) const {
  return ReadNumeric<float>(file_.get(), path_, path, H5T_NATIVE_FLOAT, shape);
}

std::vector<int64_t> H5File::ReadInt64(const std::string& path, std::vector<hsize_t>* shape) const {
  return ReadNumeric<int64_t>(file_.get(), path_, path, H5T_NATIVE_INT64, shape);
}

bool H5File::IsIntegerDataset(const std::string& path) const {
  const H5Handle dataset(H5Dopen2(file_.get(), path.c_str(), H5P_DEFAULT));
  if (!dataset.valid()) return false;
  const H5Handle type(H5Dget_type(dataset.get()));
  return H5Tget_class(type.get()) == H5T_INTEGER;
}

std::string H5File::ReadStringAttribute(const std::string& path, const std::string& name) const {
  const H5Handle object(H5Oopen(file_.get(), path.empty() ? "/" : path.c_str(), H5P_DEFAULT));
  if (!object.valid() || H5Aexists(object.get(), name.c_str()) <= 0) return "";
  const H5Handle attribute(H5Aopen(object.get(), name.c_str(), H5P_DEFAULT));
  const H5Handle type(H5Aget_type(attribute.get()));
  SG_CHECK(H5Tget_class(type.get()) == H5T_STRING, path_, ": attribute '", name, "' of '", path, "' is not a string");
  SG_CHECK(H5Tis_variable_str(type.get()) <= 0, path_, ": attribute '", name, "' is a variable-length string");
  // H5Aread writes one string per element: only a single string fits the buffer.
  const H5Handle space(H5Aget_space(attribute.get()));
  SG_CHECK(H5Sget_simple_extent_npoints(space.get()) == 1, path_, ": attribute '", name, "' of '", path,
           "' is not a single string");
  const size_t size = H5Tget_size(type.get());
  SG_CHECK(size <= static_cast<size_t>(GetInputLimits().max_dataset_bytes), path_, ": attribute '", name, "' declares ",
           size, " bytes");
  std::string value(size, '\0');
  SG_CHECK(H5Aread(attribute.get(), type.get(), value.data()) >= 0, path_, ": cannot read attribute '", name, "'");
  value.erase(value.find_last_not_of('\0') + 1);
  return value;
}

void H5File::CopyFrom(const H5File& source, const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash != std::string::npos) CreateGroups(path.substr(0, slash));
  SG_CHECK(H5Ocopy(source.id(), path.c_str(), file_.get(), path.c_str(), H5P_DEFAULT, H5P_DEFAULT) >= 0, path_,
           ": cannot copy '", path, "' from ", source.Path());
}

H5Handle MakeFloat16Type() {
  H5Handle type(H5Tcopy(H5T_IEEE_F32LE));
  H5Tset_fields(type.get(), 15, 10, 5, 0, 10);
  H5Tset_size(type.get(), 2);
  H5Tset_ebias(type.get(), 15);
  return type;
}

}  // namespace sceneglue
