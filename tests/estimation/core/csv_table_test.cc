#include "core/csv_table.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"

namespace aida {
namespace {

namespace fs = std::filesystem;

fs::path WriteTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("aida_csv_" + std::to_string(::getpid()) + "_" + name);
  WriteFileAtomically(p, [&](std::ostream& o) { o << text; });
  return p;
}

TEST(CsvTable, ReadsColumnsTextAndNumbers) {
  const fs::path p = WriteTemp("ok.csv", "model,group,mae\r\naida,dense,0.25\n\nidm,sparse,-1e-3\n");
  const CsvTable t = CsvTable::Read(p);
  ASSERT_EQ(t.num_rows(), 2u);
  EXPECT_EQ(t.Text(1, t.Column("group")), "sparse");
  EXPECT_DOUBLE_EQ(t.Number(0, t.Column("mae")), 0.25);
  EXPECT_DOUBLE_EQ(t.Number(1, 2), -1e-3);
  fs::remove(p);
}

// Each error names the file, the 1-based line (blank lines counted) and the field.
TEST(CsvTable, ErrorsNameFileLineAndField) {
  const fs::path p = WriteTemp("bad.csv", "a,b\n1,2\n\n3,x\n4,nan\n5\n");
  try {
    CsvTable::Read(p);
    FAIL() << "short row accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 6);
  }
  const fs::path q = WriteTemp("bad2.csv", "a,b\n1,2\n\n3,x\n4,nan\n");
  const CsvTable t = CsvTable::Read(q);
  try {
    t.Number(1, 1);
    FAIL() << "non-number accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 4);
    EXPECT_EQ(e.where().field, "b");
    EXPECT_NE(std::string(e.what()).find(q.string()), std::string::npos);
  }
  EXPECT_THROW(t.Number(2, 1), InputError);
  EXPECT_TRUE(std::isnan(t.Number(2, 1, /*allow_non_finite=*/true)));
  EXPECT_THROW(t.Column("c"), InputError);
  fs::remove(p);
  fs::remove(q);
}

TEST(CsvTable, EmptyFileIsAnError) {
  const fs::path p = WriteTemp("empty.csv", "");
  EXPECT_THROW(CsvTable::Read(p), InputError);
  fs::remove(p);
}

}  // namespace
}  // namespace aida
