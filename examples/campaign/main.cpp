// dac_campaign — robustness studies: one scenario (dac_lwr_phantom, dac_planar_known,
// dac_planar_unknown) run over a design of parameter values and seeds, in process, on every
// core (or across an MPI job), with a journal to resume from. See examples/README.md and
// campaign.h for the spec and the outputs.
//
//   dac_campaign SPEC [--out DIR] [--workers N] [--resume] [--force] [--keep-logs]
//                [--no-plots] [--limit K] [--dry-run]
#include <iostream>

#include <CLI/CLI.hpp>

#include "dac/diagrams/campaign/campaign.h"
#include "dac/systems/analysis/campaign/mpi_engine.h"
#include "examples/common/cli.h"

namespace {

namespace cp = dac::campaign;

// The one place that picks the engine: MPI when launched by mpirun/srun (and built with MPI),
// else a thread pool of `workers` (0: one per core).
std::unique_ptr<cp::Engine> MakeEngine(int workers) {
  if (cp::LaunchedUnderMpi()) return cp::MakeMpiEngine(workers > 0 ? workers : 1);
  return cp::MakeLocalEngine(workers);
}

// --dry-run: the spec checked, every distinct run built; the design's size.
void DryRun(const cp::Campaign& campaign) {
  const std::size_t built = campaign.BuildDistinctRuns();
  std::cout << "dac_campaign: " << campaign.spec().name << ": valid; " << campaign.design().size()
            << " points x " << campaign.spec().seeds << " seeds = " << campaign.num_runs()
            << " runs of " << campaign.scenario().program() << "; " << built
            << (built == 1 ? " run" : " distinct runs") << " built (every file opened)\n";
}

void PrintReport(const cp::Campaign& campaign, const cp::CampaignReport& report) {
  std::cout << "dac_campaign: " << campaign.spec().name << ": " << report.ran << " runs now, "
            << report.resumed << " from the journal, " << (report.ok + report.errors) << "/"
            << report.total << " finished (" << report.errors << " errors, " << report.failures
            << " failures)" << (report.complete ? "" : ", INCOMPLETE") << "\nfiles:\n";
  for (const auto& f : report.files) std::cout << "  " << f.string() << "\n";
}

// A campaign whose finished runs all errored measured nothing: an error (after the outputs),
// with the count and the first error. Some errors among ok runs are results: exit 0.
void CheckNotAllErrored(const cp::CampaignReport& report) {
  if (report.ok > 0 || report.errors == 0) return;
  const std::string of = report.errors < report.total
                             ? " (of " + std::to_string(report.total) + " in the design)"
                             : "";
  throw std::runtime_error("all " + std::to_string(report.errors) + " finished runs errored" + of +
                           "; the first, run " + std::to_string(report.first_error_run) + ": " +
                           report.first_error);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Robustness campaign: a scenario over a design of parameters and seeds"};
  std::string spec_file;
  cp::CampaignOptions options;
  int workers = 0;
  std::size_t limit = 0;
  bool dry_run = false;
  app.add_option("SPEC", spec_file, "campaign spec (.yaml, .yml or .json)")->required();
  app.add_option("--out", options.out, "output folder (default: out)");
  app.add_option("--workers", workers, "worker threads (0: one per core)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--resume", options.resume, "go on with DIR/<name>.journal");
  app.add_flag("--force", options.force, "start over, replacing DIR/<name>.journal");
  app.add_flag("--keep-logs", options.keep_logs, "write each run's log as DIR/<name>_logs/*.csv");
  app.add_flag("--no-plots", options.no_plots, "skip the matplotlib plots");
  app.add_option("--limit", limit, "run only the first K pending runs (tests)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--dry-run", dry_run,
               "validate the spec, build the first run of each distinct combination of its "
               "non-numeric values (opening every file a run reads), print the design's size");
  app.footer(
      "Exit status: 0 when the campaign ran, also if some runs errored (each is a result: counted "
      "in the last line, in the table and in the summary's errors); non-zero for a bad command "
      "line or spec, a folder another campaign holds, a journal refused, or a campaign whose "
      "finished runs all errored (after writing its outputs; the message gives the count and the "
      "first error).");
  CLI11_PARSE(app, argc, argv);
  if (limit > 0) options.limit = limit;
  options.progress = &std::cerr;
  return dac::examples::RunMain("dac_campaign", [&] {
    if (options.resume && options.force) {
      throw std::invalid_argument("--resume and --force exclude each other");
    }
    const cp::Campaign campaign(cp::LoadSpec(spec_file));
    if (dry_run) return DryRun(campaign);
    std::unique_ptr<cp::Engine> engine = MakeEngine(workers);
    const cp::CampaignReport report = cp::RunCampaign(campaign, *engine, options);
    if (!engine->is_root()) return;
    PrintReport(campaign, report);
    engine.reset();  // every rank has finished its runs: finalise MPI before an error
    CheckNotAllErrored(report);
  });
}
