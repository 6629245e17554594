#pragma once
// Spectrum files: CSV with `#` comment lines, an optional header, then rows of
// `wavelength_nm,value[,value...]` (one value column per spectrum; a header names them).
// Wavelengths strictly increase; every number is finite and no value is negative.
#include "engine/spectral/spectrum.h"

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace rad::spectral {

struct SpectrumTable {
  std::string source;                      // the file, for messages
  std::vector<std::string> columns;        // the value columns' names ("value" without a header)
  std::vector<double> wavelengths_nm;
  std::vector<std::vector<double>> values;  // values[column][row]
  std::vector<size_t> lines;                // each row's line in the file, for later messages

  // The column called `column`, or the only one when `column` is empty. Throws InputError
  // "<source>: ..." naming the columns there are when it is not found or is ambiguous.
  SampledSpectrum spectrum(std::string_view column, Outside outside) const;
};

// Parses CSV text held in memory; `source` names it in messages. Throws InputError
// "<source>:<line>: <what is wrong>" (or "<source>: <what>" for the file as a whole). Never
// anything else, whatever the bytes: fuzz targets call this.
SpectrumTable parseSpectrumCsv(std::string_view text, const std::string& source);

// Reads and parses a file. Throws InputError, also when it cannot be read.
SpectrumTable readSpectrumCsv(const std::filesystem::path& path);

}  // namespace rad::spectral
