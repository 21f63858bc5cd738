# server/: the fieldtune executable, in rooms that are libraries (DESIGN.md, layout). Each room's target links only
# the rooms below it, and the rooms' include rules (only store/ sees SQLite, only http/ sees httplib, no room
# includes one above it) are checked by tests/structure/include_rules_check.py:
#   base  <- store <- codec <- live <- http <- cli
add_subdirectory(base)
add_subdirectory(store)
add_subdirectory(codec)
add_subdirectory(live)
add_subdirectory(http)
add_subdirectory(cli)
