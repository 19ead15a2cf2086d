# reports: accuracy reports for people (HTML, Markdown, CSV) and their gnuplot figures.
add_library(rovio_reports report_document.cc report_writer.cc gnuplot.cc plots.cc evaluation_report.cc)
add_library(rovio::reports ALIAS rovio_reports)
target_link_libraries(rovio_reports PUBLIC rovio::eval)
