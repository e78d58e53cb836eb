// The sample CSV of docs/contracts.md §2: one header line, then one row per ImuSample.
//   CsvColumnMap     header -> column/unit mapping; parses one row (no files involved)
//   SampleCsvReader  fast file reader
//   SampleCsvWriter  buffered, atomic writer in SI units, bit-exact round trip
#pragma once

#include "io/csv_column_map.hpp"
#include "io/decimal_seconds.hpp"
#include "io/sample_csv_reader.hpp"
#include "io/sample_csv_writer.hpp"
