// placeholder, filled in next commit
