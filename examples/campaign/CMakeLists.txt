# dac_campaign: the command line of a robustness study (dac::campaigns, dac::campaign_mpi).
dac_add_example(dac_campaign SOURCES main.cpp LIBS dac_example_cli dac::campaigns dac::campaign_mpi)
