#pragma once

// gnuplot as a child process: a script in (data inline as datablocks, no file
// read), an SVG (or PNG) out, within a time limit. Debian's gnuplot-nox.
//
// SVGs are made embeddable: every id="..." and its references (url(#...),
// href="#...", xlink:href="#...") get a per-plot prefix, so several plots can
// be inlined in one page; gnuplot's version comment and <title> are removed so
// that the same data gives the same bytes. docs/metrics.md.

#include <stdexcept>
#include <string>
#include <vector>

namespace rovio {

// gnuplot missing, failing, or too slow. what(): one line, e.g.
// "gnuplot: not found (install gnuplot-nox)" or "gnuplot: timed out after 20 s".
class GnuplotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct GnuplotOptions {
  std::string executable = "gnuplot";  // looked up on PATH; ROVIO_GNUPLOT overrides
  double timeout_s = 20.0;
  int width_px = 720;
  int height_px = 420;
};

// True when the executable runs (`gnuplot --version` succeeds).
bool GnuplotAvailable(const GnuplotOptions& options = {});

// Runs `script` after "set terminal svg size W,H dynamic enhanced font 'Sans,11'"
// (or "pngcairo" for RenderPng) and "set output" to a temporary file; returns
// the output. Throws GnuplotError.
std::string RenderSvg(const std::string& script, const std::string& id_prefix, const GnuplotOptions& options = {});
std::string RenderPng(const std::string& script, const GnuplotOptions& options = {});

// The SVG post-processing above, alone (for tests).
std::string PrefixSvgIds(const std::string& svg, const std::string& prefix);
std::string StripSvgVolatile(const std::string& svg);

// A gnuplot datablock: "$NAME << EOD\n" + rows (each value with %.9g, NaN as
// "NaN", a row of no values as a blank line: a break between polylines) + "EOD\n".
std::string Datablock(const std::string& name, const std::vector<std::vector<double>>& rows);
// A gnuplot string literal: single-quoted, quotes doubled (line ends become spaces).
std::string GnuplotQuote(const std::string& text);
// A number for a gnuplot script or datablock: %.9g whatever the C locale, "NaN"
// when not finite (gnuplot has no infinities).
std::string GnuplotNumber(double value);

}  // namespace rovio
