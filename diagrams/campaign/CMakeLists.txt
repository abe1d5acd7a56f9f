# dac::campaigns — robustness studies over the experiment scenarios: the spec, its design, the
# scenarios a campaign runs (dac::experiments) and the campaign itself (the runs, the table, the
# summary, the worst runs), executed by an engine of dac::campaign_engine.
dac_add_library(campaigns
  SOURCES spec.cpp design.cpp scenario.cpp campaign.cpp
  DEPS dac::experiments dac::campaign_engine)
