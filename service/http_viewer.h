#pragma once
// The viewer and the job console on the job endpoint (docs/http-api.md, "Viewing a job", "The
// web console"):
//   GET /                      302 to v1/console
//   GET /v1/console            the job console (viewer/console.html)
//   GET /v1/jobs/{id}/view     the viewer page (viewer/index.html)
//   GET /v1/viewer/{file}      its scripts, styles and three.js
// The page's script reads the job's artifacts from /v1/jobs/{id}/artifacts/ with the token.
#include <string_view>

namespace httplib {
class Server;
}

namespace rad::service {

// The viewer's and the console's paths answer without the bearer token: a browser's address bar
// cannot send the header, and they hold no job data (the same files for every id, known or not).
bool isViewerPath(std::string_view path);

// Adds the viewer's routes. The viewer's folder is looked up per request (service/viewer_files.h),
// so a server whose viewer files are missing still serves jobs, and answers 500 here saying why.
void routeViewer(httplib::Server& server);

}  // namespace rad::service
