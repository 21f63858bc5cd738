// Tests for server/csv_reader: RFC 4180 quoting, CRLF, BOM, comment lines, and errors naming row/line/column.
#include "server/codec/csv_reader.h"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace fieldtune {
namespace {

constexpr double kExact = 0.0;  // numbers are parsed exactly (std::from_chars rounds correctly)

TEST(CsvReaderTest, ReadsTheSeedFixtureWithItsCommentHeader) {
  // tests/data/tea_bbd.csv: the seed paper's Table 2, 17 runs, 3 comment lines, columns std,omega,theta,lM,success.
  StatusOr<CsvTable> t = ReadCsvFile(std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd.csv");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  ASSERT_EQ(t->header, (std::vector<std::string>{"std", "omega", "theta", "lM", "success"}));
  ASSERT_EQ(t->rows.size(), 17u);
  EXPECT_EQ(t->lines.front(), 5) << "the first data row is on line 5 (3 comments, then the header)";
  StatusOr<std::vector<double>> success = NumericColumn(*t, t->ColumnIndex("success"));
  ASSERT_TRUE(success.ok());
  double sum = 0;
  for (double v : *success) sum += v;
  // Table 2 success rates: 58+62+30+71+56+72+52+44+74+44+38+62+45+35+38+37+49 = 867.
  EXPECT_NEAR(sum, 867.0, kExact);
  EXPECT_NEAR((*success)[8], 74.0, kExact);
}

TEST(CsvReaderTest, QuotedFieldsHoldCommasQuotesAndLineBreaks) {
  StatusOr<CsvTable> t = ParseCsv("name,note\n\"a,b\",\"say \"\"hi\"\"\"\n\"two\nlines\",x\n");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  ASSERT_EQ(t->rows.size(), 2u);
  EXPECT_EQ(t->rows[0][0], "a,b");
  EXPECT_EQ(t->rows[0][1], "say \"hi\"");
  EXPECT_EQ(t->rows[1][0], "two\nlines");
  EXPECT_EQ(t->lines[1], 3);
}

TEST(CsvReaderTest, HandlesCrlfBomAndBlankLines) {
  StatusOr<CsvTable> t = ParseCsv("\xEF\xBB\xBF# comment, with \"quote\r\n\r\nx,y\r\n1,2\r\n\r\n3,4\r\n");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->header, (std::vector<std::string>{"x", "y"}));
  ASSERT_EQ(t->rows.size(), 2u);
  EXPECT_EQ(t->rows[1], (std::vector<std::string>{"3", "4"}));
  EXPECT_EQ(t->lines[0], 4);
  EXPECT_EQ(t->lines[1], 6);
  EXPECT_EQ(t->ColumnIndex("y"), 1);
  EXPECT_EQ(t->ColumnIndex("z"), -1);
}

TEST(CsvReaderTest, LastLineWithoutNewlineAndEmptyTrailingField) {
  StatusOr<CsvTable> t = ParseCsv("a,b,c\n1,,3\n4,5,");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  ASSERT_EQ(t->rows.size(), 2u);
  EXPECT_EQ(t->rows[0][1], "");
  EXPECT_EQ(t->rows[1][2], "");
}

TEST(CsvReaderTest, ErrorsNameTheLine) {
  StatusOr<CsvTable> unterminated = ParseCsv("# c\na,b\n1,\"open\n2,3\n");
  ASSERT_FALSE(unterminated.ok());
  EXPECT_NE(unterminated.status().message().find("line 3"), std::string::npos) << unterminated.status().message();

  StatusOr<CsvTable> after_quote = ParseCsv("a,b\n\"x\"y,2\n");
  ASSERT_FALSE(after_quote.ok());
  EXPECT_NE(after_quote.status().message().find("line 2"), std::string::npos) << after_quote.status().message();

  StatusOr<CsvTable> ragged = ParseCsv("a,b\n1,2\n1,2,3\n");
  ASSERT_FALSE(ragged.ok());
  EXPECT_EQ(ragged.status().message(), "row 2 (line 3) has 3 fields but the header has 2");

  StatusOr<CsvTable> empty = ParseCsv("# only a comment\n\n");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.status().message(), "the file has no header row");
}

TEST(CsvReaderTest, MissingFileIsNotFoundAndNamesThePath) {
  StatusOr<CsvTable> t = ReadCsvFile("no_such_dir/no_such_file.csv");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code(), StatusCode::kNotFound);
  EXPECT_NE(t.status().message().find("no_such_dir/no_such_file.csv"), std::string::npos);
}

TEST(CsvReaderTest, NumericColumnNamesRowLineAndColumnOfABadValue) {
  StatusOr<CsvTable> t = ParseCsv("# c\nx,theta\n1, 2.5 \n2,abc\n3,\n");
  ASSERT_TRUE(t.ok());
  StatusOr<std::vector<double>> x = NumericColumn(*t, 0);
  ASSERT_TRUE(x.ok());
  EXPECT_EQ(*x, (std::vector<double>{1, 2, 3}));
  StatusOr<std::vector<double>> theta = NumericColumn(*t, 1);
  ASSERT_FALSE(theta.ok());
  EXPECT_EQ(theta.status().message(), "row 2 (line 4), column 'theta': 'abc' is not a number");

  StatusOr<CsvTable> t2 = ParseCsv("x\n1\n\"\"\n");
  ASSERT_TRUE(t2.ok());
  StatusOr<std::vector<double>> blank = NumericColumn(*t2, 0);
  ASSERT_FALSE(blank.ok());
  EXPECT_EQ(blank.status().message(), "row 2 (line 3), column 'x': is empty");
}

TEST(CsvReaderTest, ParseFiniteNumberRejectsNonFiniteAndTrailingText) {
  double v = 0;
  EXPECT_TRUE(ParseFiniteNumber(" -1.5e2 ", &v));
  EXPECT_NEAR(v, -150.0, kExact);
  EXPECT_TRUE(ParseFiniteNumber("+3.005", &v));
  EXPECT_NEAR(v, 3.005, kExact);
  for (const char* bad : {"", " ", "nan", "inf", "-Infinity", "1e999", "3.0x", "1,5", "+-2", "0x10"}) {
    EXPECT_FALSE(ParseFiniteNumber(bad, &v)) << "'" << bad << "' must not parse";
  }
}

TEST(CsvReaderTest, RandomInputEitherParsesConsistentlyOrFailsCleanly) {
  // Invariants of any successful parse: every row has as many fields as the header, lines strictly increase.
  constexpr int kInputs = 3000;
  constexpr int kMaxLength = 40;
  const std::string alphabet = ",\"\n\r#a1 \xEF";
  std::mt19937 rng(20261214);  // fixed seed: the same inputs every run
  int parsed = 0;
  for (int i = 0; i < kInputs; ++i) {
    std::string text;
    const int length = static_cast<int>(rng() % kMaxLength);
    for (int c = 0; c < length; ++c) text += alphabet[rng() % alphabet.size()];
    StatusOr<CsvTable> t = ParseCsv(text);
    if (!t.ok()) {
      EXPECT_FALSE(t.status().message().empty());
      EXPECT_EQ(t.status().message().find('\n'), std::string::npos) << "one-line errors";
      continue;
    }
    ++parsed;
    ASSERT_EQ(t->rows.size(), t->lines.size());
    for (size_t r = 0; r < t->rows.size(); ++r) {
      EXPECT_EQ(t->rows[r].size(), t->header.size()) << "input: " << text;
      if (r > 0) {
        EXPECT_GT(t->lines[r], t->lines[r - 1]) << "input: " << text;
      }
    }
  }
  EXPECT_GT(parsed, 0) << "some random inputs are valid CSV";
}

}  // namespace
}  // namespace fieldtune
