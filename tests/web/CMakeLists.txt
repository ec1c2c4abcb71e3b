# The web view in a real browser (headless Chromium through Selenium, Debian's python3-selenium and
# chromium-driver; Pillow decodes the exported GIF). Skipped (77) when they are missing.
foreach(test InprocessPageDrawsAndObeysTheButtons ReplayPagePlaysStepsScrubsAndJumps
        ReplayPageNeverDrawsAnOlderFrameAfterASeek GifExportDecodesToTheRecordedRound)
  add_test(NAME WebBrowserTest.${test}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                   WebBrowserTest.${test}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(WebBrowserTest.${test} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()
add_test(NAME ExportTest.Mp4ExportHasOneFramePerRecordedCycle
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                 ExportTest.Mp4ExportHasOneFramePerRecordedCycle
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(ExportTest.Mp4ExportHasOneFramePerRecordedCycle PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
