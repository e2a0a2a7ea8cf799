proxies: &p [area, *p]
