// A prepared SQLite statement with checked binds and typed column reads,
// shared by the database's translation units (not a public interface).
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "util/error.h"

namespace sceneglue::internal {

// Owns a prepared statement; binds and reads with 1-based / 0-based indices as SQLite does.
class Statement {
 public:
  Statement(sqlite3* db, sqlite3_stmt* stmt, std::string context)
      : db_(db), stmt_(stmt), context_(std::move(context)) {}
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;

  Statement& Bind(int i, int64_t v) { return Check(sqlite3_bind_int64(stmt_, i, v)); }
  Statement& Bind(int i, double v) { return Check(sqlite3_bind_double(stmt_, i, v)); }
  Statement& Bind(int i, const std::string& v) {
    return Check(sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& BindBlob(int i, const void* data, size_t bytes) {
    return Check(sqlite3_bind_blob(stmt_, i, bytes == 0 ? "" : data, static_cast<int>(bytes), SQLITE_TRANSIENT));
  }
  Statement& BindNull(int i) { return Check(sqlite3_bind_null(stmt_, i)); }
  // True while a row is available.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    SG_THROW(context_, ": ", sqlite3_errmsg(db_));
  }
  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Double(int col) const { return sqlite3_column_double(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string Text(int col) const {
    const unsigned char* text = sqlite3_column_text(stmt_, col);
    return text ? reinterpret_cast<const char*>(text) : "";
  }
  template <typename T>
  std::vector<T> Blob(int col) const {
    const int bytes = sqlite3_column_bytes(stmt_, col);
    const void* data = sqlite3_column_blob(stmt_, col);
    SG_CHECK(bytes % sizeof(T) == 0, context_, ": blob of ", bytes, " bytes is not a multiple of ", sizeof(T));
    std::vector<T> out(bytes / sizeof(T));
    if (bytes > 0) std::memcpy(out.data(), data, bytes);
    return out;
  }

 private:
  Statement& Check(int rc) {
    SG_CHECK(rc == SQLITE_OK, context_, ": ", sqlite3_errmsg(db_));
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_;
  std::string context_;
};

}  // namespace sceneglue::internal

// Inside ColmapDatabase members: a statement on this database, errors naming it.
#define SG_STATEMENT(name, sql) ::sceneglue::internal::Statement name(db_, Prepare(sql), Context())
