# Copies IDL without its @final annotations (the types then take idlc's
# default extensibility). Invoked as cmake -DIN=... -DOUT=... -P strip_final.cmake
file(READ ${IN} text)
string(REPLACE "@final" "" text "${text}")
file(WRITE ${OUT} "${text}")
