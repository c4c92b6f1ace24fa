# RAII over SQLite 3 (Debian libsqlite3-dev): the embedded store of the services.
find_package(SQLite3 REQUIRED)
ldst_add_library(ldst_sqlite SOURCES sqlite.cpp DEPS ldst_base SQLite::SQLite3 fmt::fmt)
