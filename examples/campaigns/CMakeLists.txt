# The shipped campaign specs (README.md here). run_robustness_campaign runs the robustness study
# into <source>/out/campaigns on every core; it resumes a stopped run from its journal.
add_custom_target(run_robustness_campaign
  COMMAND dac_campaign ${CMAKE_CURRENT_SOURCE_DIR}/robustness.yaml --out ${PROJECT_SOURCE_DIR}/out/campaigns
          --resume
  DEPENDS dac_campaign USES_TERMINAL
  COMMENT "Running the robustness campaign (1000 LWR phantom runs) into ${PROJECT_SOURCE_DIR}/out/campaigns")
