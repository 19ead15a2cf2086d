// rovio: the Rovio Workbench command line.

#include <CLI/CLI.hpp>

#include <iostream>

#include "apps/calibrate_command.h"
#include "apps/capture_command.h"
#include "apps/classify_command.h"
#include "apps/command_exit.h"
#include "apps/dataset_command.h"
#include "apps/evaluate_command.h"
#include "apps/explore_command.h"
#include "apps/fit_curve_command.h"
#include "apps/intrinsics_command.h"
#include "apps/provenance.h"
#include "apps/report_command.h"
#include "apps/sim_server_command.h"
#include "apps/synth_command.h"
#include "apps/train_colors_command.h"
#include "core/error.h"
#include "robot/rovio_client.h"

int main(int argc, char** argv) {
  CLI::App app{"Rovio Workbench: calibration and evaluation for camera-only robot mapping.", "rovio"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "rovio 0.1.0");
  rovio::RegisterSynthCommand(app);
  rovio::RegisterFitCurveCommand(app);
  rovio::RegisterIntrinsicsCommand(app);
  rovio::RegisterCalibrateCommand(app);
  rovio::RegisterTrainColorsCommand(app);
  rovio::RegisterClassifyCommand(app);
  rovio::RegisterEvaluateCommand(app);
  rovio::RegisterReportCommand(app);
  rovio::RegisterSimServerCommand(app);
  rovio::RegisterCaptureCommand(app);
  rovio::RegisterExploreCommand(app);
  rovio::RegisterDatasetCommand(app);
  rovio::RememberCommandLine(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, exit 2: bad usage.
    std::cerr << "rovio: " << e.what() << " (see rovio --help)\n";
    return 2;
  } catch (const rovio::InputError& e) {
    std::cerr << "rovio: " << e.what() << "\n";
    return 2;
  } catch (const rovio::CommandExit& e) {
    if (*e.what()) std::cerr << "rovio: " << e.what() << "\n";
    return e.code();
  } catch (const rovio::RovioError& e) {
    // The robot failed or went away: the message names it, the request and the failure.
    std::cerr << "rovio: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "rovio: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
