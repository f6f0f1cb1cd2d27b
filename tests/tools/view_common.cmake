# The X server the view tests draw on: the display when there is one, else
# xvfb-run with a 1280x720 screen (WRAP before the command); VIEW_SKIP when
# neither is there.
set(WRAP "")
set(VIEW_SKIP FALSE)
if(NOT DEFINED ENV{DISPLAY} OR "$ENV{DISPLAY}" STREQUAL "")
  find_program(XVFB_RUN xvfb-run)
  if(XVFB_RUN)
    set(WRAP ${XVFB_RUN} -a -s "-screen 0 1280x720x24")
  else()
    message(STATUS "SKIPPED: no display and no xvfb-run (apt-get install xvfb): the viewer is not tested here")
    set(VIEW_SKIP TRUE)
  endif()
endif()
