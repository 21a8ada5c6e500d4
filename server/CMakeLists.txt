# server: the HTTP service (issue 4). Nothing is built here yet.
